// The bad-input contract of the `gpsplace` program, one test per row of the table in README.md
// ("Bad input"): what each entry point prints, its exit code, and what it leaves behind.
//   CLI arguments    unknown command / option, missing or out-of-range value  -> exit 2, usage
//   YAML configs     unknown key, wrong type, not YAML, missing file           -> exit 2, file + key
//   URDF files       missing, malformed, unknown link, mesh geometry           -> exit 2, element
//   blobs            inspect: exit 1, eval: exit 2, "<status> at byte <n> (<field>)"; file kept
//   interrupted training (SIGINT after the first blob)  -> exit 130, a run directory whose
//                    controller.blob validates and whose log.csv and summary.json agree
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "blob_writer.hpp"
#include "fuzz_inputs.hpp"

namespace gpsplace {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("gpsplace_badinput_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs the program with `args` (a shell word list), capturing stdout and stderr.
CliResult run(const std::string& args) {
  const fs::path d = temp_dir("run");
  const std::string cmd = std::string(GPSPLACE_CLI) + " " + args + " >" + (d / "out").string() + " 2>" + (d / "err").string();
  const int rc = std::system(cmd.c_str());
  CliResult r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(d / "out"), slurp(d / "err")};
  fs::remove_all(d);
  return r;
}

std::string src(const std::string& rel) { return std::string(GPSPLACE_SOURCE_DIR) + "/" + rel; }

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// peg.yaml with one line replaced (the first line containing `from`), indentation included.
std::string peg_yaml_with(const std::string& from, const std::string& to) {
  std::string y = slurp(src("host/configs/peg.yaml"));
  size_t at = y.find(from);
  if (at == std::string::npos) throw std::runtime_error("peg.yaml has no '" + from + "'");
  at = y.rfind('\n', at) + 1;  // the whole line (npos + 1 == 0 on the first line)
  const size_t end = y.find('\n', at);
  y.replace(at, end - at, to);
  return y;
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE((haystack).find(needle), std::string::npos) << "missing '" << (needle) << "' in:\n" << (haystack)

// ---- CLI arguments --------------------------------------------------------------------------

TEST(CliContract, UnknownCommand) {
  const CliResult r = run("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_CONTAINS(r.err, "unknown command 'frobnicate'");
  EXPECT_CONTAINS(r.err, "usage: gpsplace");
}

TEST(CliContract, UnknownOption) {
  for (const char* cmd : {"train --config x.yaml --out y --frobnicate", "inspect --frobnicate b.blob",
                          "eval --blob b.blob --frobnicate", "sim fk --link tool0 --q 0 --frobnicate"}) {
    const CliResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_CONTAINS(r.err, "frobnicate");
  }
}

TEST(CliContract, MissingRequiredOption) {
  const CliResult r = run("train --out " + temp_dir("missing_required").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_CONTAINS(r.err, "--config");
}

TEST(CliContract, OutOfRangeValues) {
  const fs::path d = temp_dir("range");
  struct C {
    std::string args, names;
  };
  const C cases[] = {
      {"train --config " + src("host/configs/peg.yaml") + " --out " + (d / "o").string() + " --iterations 0", "--iterations"},
      {"train --config " + src("host/configs/peg.yaml") + " --out " + (d / "o").string() + " --iterations many", "--iterations"},
      {"eval --blob x.blob --task peg --runs 0", "--runs"},
      {"eval --blob x.blob --task peg --runs -3", "--runs"},
      {"sim bench --seconds -1", "--seconds"},
  };
  for (const C& c : cases) {
    const CliResult r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_CONTAINS(r.err, c.names);
  }
  EXPECT_FALSE(fs::exists(d / "o")) << "a refused command wrote its output directory";
}

// ---- YAML configs ---------------------------------------------------------------------------

TEST(CliContract, ConfigErrorsNameFileAndKey) {
  const fs::path d = temp_dir("yaml");
  struct C {
    const char* name;
    std::string yaml;
    std::vector<std::string> mentions;
  };
  const C cases[] = {
      {"unknown key", peg_yaml_with("alpha2:", "  alhpa2: 0.1"), {"cost.alhpa2"}},
      {"unknown section", peg_yaml_with("traj_opt:", "traj_optt:"), {"traj_optt"}},
      {"wrong type", peg_yaml_with("iterations:", "  iterations: many"), {"train.iterations"}},
      {"wrong type (list for a number)", peg_yaml_with("alpha1:", "  alpha1: [1, 2]"), {"cost.alpha1"}},
      {"bad enum value", peg_yaml_with("weights:", "  weights: quadratic"), {"cost.weights"}},
      {"not YAML", "task: [peg\nplant: {", {"not valid YAML"}},
      {"not a map", "- 1\n- 2\n", {"map"}},
  };
  int index = 0;
  for (const C& c : cases) {
    const fs::path cfg = d / ("config_" + std::to_string(index++) + ".yaml");
    write_text(cfg, c.yaml);
    const fs::path out = d / "out";
    const CliResult r = run("train --config " + cfg.string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.err;
    EXPECT_CONTAINS(r.err, cfg.string());
    for (const std::string& m : c.mentions) EXPECT_CONTAINS(r.err, m);
    EXPECT_FALSE(fs::exists(out / "controller.blob")) << c.name << ": nothing is written for a bad config";
  }
  const CliResult missing = run("train --config " + (d / "nope.yaml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_CONTAINS(missing.err, (d / "nope.yaml").string());
  // eval reads configs through the same loader.
  write_text(d / "eval.yaml", peg_yaml_with("alpha2:", "  alhpa2: 0.1"));
  const std::vector<uint8_t> blob = host::write_blob(fuzzinput::small_spec(4, 20, 6, 3, 1));
  host::write_blob_file_atomic((d / "b.blob").string(), blob);
  const CliResult ev = run("eval --blob " + (d / "b.blob").string() + " --config " + (d / "eval.yaml").string());
  EXPECT_EQ(ev.exit_code, 2);
  EXPECT_CONTAINS(ev.err, "cost.alhpa2");
}

// ---- URDF files -----------------------------------------------------------------------------

const char* kQ = "--q 0,-1.49,1.84,-1.92,-1.57,0";

TEST(CliContract, UrdfErrorsNameTheElement) {
  const fs::path d = temp_dir("urdf");
  const std::string good = slurp(src("sim/models/ur10.urdf"));
  ASSERT_FALSE(good.empty());
  // Baseline: the shipped model works.
  EXPECT_EQ(run("sim fk --urdf " + src("sim/models/ur10.urdf") + " --link tool0 " + kQ).exit_code, 0);

  const CliResult missing = run("sim fk --urdf " + (d / "none.urdf").string() + " --link tool0 " + kQ);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_CONTAINS(missing.err, (d / "none.urdf").string());

  write_text(d / "malformed.urdf", good.substr(0, good.size() / 2));  // cut mid-document
  const CliResult malformed = run("sim fk --urdf " + (d / "malformed.urdf").string() + " --link tool0 " + kQ);
  EXPECT_EQ(malformed.exit_code, 2);
  EXPECT_CONTAINS(malformed.err, "malformed.urdf");

  const CliResult unknown = run("sim fk --urdf " + src("sim/models/ur10.urdf") + " --link no_such_link " + kQ);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_CONTAINS(unknown.err, "no_such_link");

  const CliResult unknown_base = run("sim fk --urdf " + src("sim/models/ur10.urdf") + " --base no_base --link tool0 " + kQ);
  EXPECT_EQ(unknown_base.exit_code, 2);
  EXPECT_CONTAINS(unknown_base.err, "no_base");

  // A collision mesh on the first link with collision geometry.
  std::string meshed = good;
  const size_t collision = meshed.find("<collision");
  ASSERT_NE(collision, std::string::npos);
  const size_t geometry = meshed.find("<geometry>", collision);
  ASSERT_NE(geometry, std::string::npos);
  const size_t shape = meshed.find('<', geometry + 1);
  const size_t shape_end = meshed.find("/>", shape);
  ASSERT_NE(shape_end, std::string::npos);
  meshed.replace(shape, shape_end + 2 - shape, "<mesh filename=\"package://ur10/shoulder.stl\"/>");
  ASSERT_NE(meshed, good) << "no collision geometry found to replace";
  write_text(d / "mesh.urdf", meshed);
  const CliResult mesh = run("sim fk --urdf " + (d / "mesh.urdf").string() + " --link tool0 " + kQ);
  EXPECT_EQ(mesh.exit_code, 2);
  EXPECT_CONTAINS(mesh.err, "shoulder.stl");
  EXPECT_CONTAINS(mesh.err, "link '");

  const CliResult bad_q = run("sim fk --urdf " + src("sim/models/ur10.urdf") + " --link tool0 --q 0,1,nan");
  EXPECT_EQ(bad_q.exit_code, 2);
}

// ---- Blobs ----------------------------------------------------------------------------------

TEST(CliContract, BadBlobsNameStatusAndByte) {
  const fs::path d = temp_dir("blobs");
  const std::vector<uint8_t> good = host::write_blob(fuzzinput::small_spec(4, 20, 6, 3, 1));
  struct C {
    const char* name;
    std::vector<uint8_t> bytes;
    std::string message;
  };
  std::vector<uint8_t> bad_crc = good;
  bad_crc[200] ^= 1;
  std::vector<uint8_t> truncated(good.begin(), good.begin() + good.size() / 2);
  std::vector<uint8_t> nan_gain = good;
  const uint32_t tvlg = read_u32_le(good.data() + section_entry_offset(0) + entry_offset::kOffset);
  write_u32_le(nan_gain.data() + tvlg + 16 + 8, 0x7fc00000u);
  fuzzinput::reseal(&nan_gain);
  std::vector<uint8_t> bad_magic = good;
  bad_magic[0] = 'X';
  const std::vector<C> cases = {
      {"crc", bad_crc, "kBadCrc at byte 4 (header.crc32)"},
      {"truncated", truncated, "kTruncated at byte 12 (header.total_size)"},
      {"nan", nan_gain, "kNonFiniteValue at byte " + std::to_string(tvlg + 24) + " (tvlg.K_t)"},
      {"magic", bad_magic, "kBadMagic at byte 0 (header.magic)"},
      {"empty", {}, "kTruncated at byte 0 (header)"},
  };
  for (const C& c : cases) {
    const fs::path p = d / (std::string(c.name) + ".blob");
    host::write_blob_file_atomic(p.string(), c.bytes);
    const CliResult inspect = run("inspect " + p.string());
    EXPECT_EQ(inspect.exit_code, 1) << c.name << "\n" << inspect.err;
    EXPECT_CONTAINS(inspect.err, c.message);
    EXPECT_CONTAINS(inspect.err, p.string());
    const CliResult json = run("inspect --json " + p.string());
    EXPECT_EQ(json.exit_code, 1) << c.name;
    const CliResult eval = run("eval --blob " + p.string() + " --task peg --runs 1");
    EXPECT_EQ(eval.exit_code, 2) << c.name << "\n" << eval.err;
    EXPECT_CONTAINS(eval.err, c.message);
    // The file is read, never modified.
    const std::string after = slurp(p);
    EXPECT_EQ(std::vector<uint8_t>(after.begin(), after.end()), c.bytes) << c.name;
  }
  const CliResult missing = run("inspect " + (d / "none.blob").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_CONTAINS(missing.err, (d / "none.blob").string());
  // A valid blob of other dimensions than the task's (M = 2, not the 4 peg targets): refused.
  const fs::path other = d / "other.blob";
  host::write_blob_file_atomic(other.string(), host::write_blob(fuzzinput::small_spec(2, 20, 6, 3, 2)));
  EXPECT_EQ(run("inspect " + other.string()).exit_code, 0);
  const CliResult mismatch = run("eval --blob " + other.string() + " --task peg --runs 1");
  EXPECT_EQ(mismatch.exit_code, 2) << mismatch.err;
}

// ---- Interrupted training -------------------------------------------------------------------

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string l; std::getline(s, l);) {
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

TEST(CliContract, InterruptedTrainingKeepsTheLastGoodIteration) {
  const fs::path d = temp_dir("sigint");
  // One target, three samples per condition: short iterations; many of them, so that the
  // interrupt lands mid-run.
  std::string yaml = peg_yaml_with("targets:", "  targets: [[-0.70, -0.16, 0.17]]");
  const size_t itr = yaml.find("iterations: 15");
  ASSERT_NE(itr, std::string::npos);
  yaml.replace(itr, 14, "iterations: 40");
  const size_t spc = yaml.find("samples_per_condition: 5");
  ASSERT_NE(spc, std::string::npos);
  yaml.replace(spc, 24, "samples_per_condition: 3");
  write_text(d / "short.yaml", yaml);
  const fs::path out = d / "run";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = (d / "train.out").string(), err = (d / "train.err").string();
    if (!freopen(log.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(127);
    execl(GPSPLACE_CLI, GPSPLACE_CLI, "train", "--config", (d / "short.yaml").c_str(), "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the first iteration's blob, then interrupt.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(12);
  bool appeared = false;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(out / "controller.blob")) {
      appeared = true;
      break;
    }
    if (waitpid(pid, &status, WNOHANG) == pid) FAIL() << "train exited early:\n" << slurp(d / "train.err");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!appeared) kill(pid, SIGKILL);
  ASSERT_TRUE(appeared) << "no controller.blob within the time limit";
  ASSERT_EQ(kill(pid, SIGINT), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "train did not exit normally after SIGINT";
  const std::string err = slurp(d / "train.err");
  EXPECT_EQ(WEXITSTATUS(status), 130) << err;
  EXPECT_CONTAINS(err, "interrupted after");

  // The run directory: exactly the three outputs (no temporary files left behind).
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"controller.blob", "log.csv", "summary.json"}));

  host::ValidatedBlob blob;
  std::string message;
  ASSERT_TRUE(host::read_blob_file((out / "controller.blob").string(), &blob, &message)) << message;
  EXPECT_EQ(blob.status, Status::kOk) << host::describe_blob_error(blob.error);
  EXPECT_EQ(blob.view.tvlg.conditions, 1u);

  const std::vector<std::string> log = lines_of(slurp(out / "log.csv"));
  ASSERT_GE(log.size(), 2u) << "log.csv has no iteration row";
  const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const size_t completed = summary.at("iterations_completed").get<size_t>();
  EXPECT_TRUE(summary.at("stopped_early").get<bool>());
  EXPECT_TRUE(summary.at("error").is_null());
  EXPECT_GE(completed, 1u);
  EXPECT_LT(completed, 40u);
  EXPECT_EQ(log.size(), completed + 1) << "one log row per completed iteration";
  for (size_t i = 1; i < log.size(); ++i) {
    EXPECT_EQ(log[i].substr(0, log[i].find(',')), std::to_string(i - 1)) << "row " << i;
    EXPECT_EQ(std::count(log[i].begin(), log[i].end(), ','), std::count(log[0].begin(), log[0].end(), ','));
  }
  EXPECT_CONTAINS(err, "interrupted after " + std::to_string(completed) + " iterations");
  EXPECT_EQ(summary.at("conditions").size(), 1u);
}

}  // namespace
}  // namespace gpsplace
