#include "io/npy.hpp"
#include "io/npy_read.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

namespace gpsplace::io {
namespace {

const char* kPython = "/usr/bin/python3";

bool numpy_available() {
  const std::string cmd = std::string(kPython) + " -c \"import numpy\" > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// Runs a Python snippet and returns its stdout.
std::string run_python(const std::string& code) {
  const std::string cmd = std::string(kPython) + " -c '" + code + "' 2>&1";
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return "popen failed";
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  pclose(pipe);
  return out;
}

std::string temp_dir() {
  char tmpl[] = "/tmp/gpsplace_npy_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d == nullptr ? std::string("/tmp") : std::string(d);
}

TEST(Npy, NumpyReadsBackShapesAndValues) {
  if (!numpy_available()) GTEST_SKIP() << "numpy is not available to " << kPython;
  const std::string dir = temp_dir();
  std::string error;

  Eigen::MatrixXd m(3, 4);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) m(i, j) = 10 * i + j + 0.25;  // C order distinguishes from Fortran
  }
  ASSERT_TRUE(write_npy_matrix(dir + "/m.npy", m, &error)) << error;
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(7, -1.5, 4.5);
  ASSERT_TRUE(write_npy_vector(dir + "/v.npy", v, &error)) << error;
  ASSERT_TRUE(write_npy_scalar(dir + "/s.npy", -3.0e-7, &error)) << error;
  std::vector<Eigen::MatrixXd> stack = {m, 2 * m};
  ASSERT_TRUE(write_npy_stack(dir + "/x.npy", stack, &error)) << error;
  const std::vector<double> big_data(2 * 3 * 4 * 5, 1.0);
  ASSERT_TRUE(write_npy(dir + "/t.npy", big_data.data(), {2, 3, 4, 5}, &error)) << error;

  const std::string out = run_python(
      "import numpy as np\n"
      "d=\"" + dir + "\"\n"
      "m=np.load(d+\"/m.npy\"); v=np.load(d+\"/v.npy\"); s=np.load(d+\"/s.npy\")\n"
      "x=np.load(d+\"/x.npy\"); t=np.load(d+\"/t.npy\")\n"
      "ok = m.shape==(3,4) and m.dtype==np.float64 and m[2,3]==23.25 and m[1,0]==10.25\n"
      "ok = ok and v.shape==(7,) and np.allclose(v, np.linspace(-1.5,4.5,7), rtol=0, atol=0)\n"
      "ok = ok and s.shape==() and float(s)==-3.0e-7\n"
      "ok = ok and x.shape==(2,3,4) and np.array_equal(x[1], 2*m)\n"
      "ok = ok and t.shape==(2,3,4,5) and t.sum()==120.0\n"
      "print(\"OK\" if ok else \"MISMATCH\", m.shape, v.shape, s.shape, x.shape, t.shape)\n");
  EXPECT_EQ(out.substr(0, 2), "OK") << out;
}

TEST(Npy, HeaderIsAlignedVersionOne) {
  const std::string dir = temp_dir();
  std::string error;
  ASSERT_TRUE(write_npy_vector(dir + "/h.npy", Eigen::VectorXd::Ones(3), &error)) << error;
  std::ifstream in(dir + "/h.npy", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(bytes[6], '\x01');
  EXPECT_EQ(bytes[7], '\x00');
  const std::size_t header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
  EXPECT_EQ((10 + header_len) % 64, 0u);
  EXPECT_EQ(bytes[10 + header_len - 1], '\n');
  EXPECT_EQ(bytes.size(), 10 + header_len + 3 * 8);
  EXPECT_NE(bytes.find("'shape': (3,)"), std::string::npos);
}

TEST(Npy, ReportsUnwritablePathAndShapeMismatch) {
  std::string error;
  EXPECT_FALSE(write_npy_vector("/nonexistent_dir_gpsplace/a.npy", Eigen::VectorXd::Ones(2), &error));
  EXPECT_NE(error.find("/nonexistent_dir_gpsplace/a.npy"), std::string::npos);
  std::vector<Eigen::MatrixXd> ragged = {Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 2)};
  EXPECT_FALSE(write_npy_stack("/tmp/unused.npy", ragged, &error));
  EXPECT_NE(error.find("matrix 1"), std::string::npos);
}

TEST(Npy, ReaderReturnsWhatTheWriterWrote) {
  const std::string dir = temp_dir();
  Eigen::MatrixXd m(2, 3);
  m << 1.5, -2.25, 3.0, 1e-300, -0.0, 7.0;
  ASSERT_TRUE(write_npy_matrix(dir + "/m.npy", m, nullptr));
  NpyArray a;
  std::string error;
  ASSERT_TRUE(read_npy(dir + "/m.npy", &a, &error)) << error;
  EXPECT_FALSE(a.is_bytes);
  ASSERT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.values[r * 3 + c], m(r, c));  // bit-exact, C order
  const std::vector<std::uint8_t> img = {0, 1, 254, 255, 128, 7};
  ASSERT_TRUE(write_npy_u8(dir + "/img.npy", img.data(), {1, 2, 3}, nullptr));
  ASSERT_TRUE(read_npy(dir + "/img.npy", &a, &error)) << error;
  EXPECT_TRUE(a.is_bytes);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_EQ(a.bytes, img);
  ASSERT_TRUE(write_npy_scalar(dir + "/s.npy", 4.5, nullptr));
  ASSERT_TRUE(read_npy(dir + "/s.npy", &a, &error)) << error;
  EXPECT_TRUE(a.shape.empty());
  ASSERT_EQ(a.values.size(), 1u);
  EXPECT_EQ(a.values[0], 4.5);
}

TEST(Npy, ReaderNamesTheFileAndTheProblem) {
  const std::string dir = temp_dir();
  ASSERT_TRUE(write_npy_vector(dir + "/v.npy", Eigen::VectorXd::Ones(4), nullptr));
  std::ifstream in(dir + "/v.npy", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto rewrite = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir + "/" + name, std::ios::binary) << content;
    return dir + "/" + name;
  };
  NpyArray a;
  std::string error;
  EXPECT_FALSE(read_npy(rewrite("short.npy", bytes.substr(0, bytes.size() - 3)), &a, &error));
  EXPECT_NE(error.find("short.npy"), std::string::npos);
  EXPECT_NE(error.find("data bytes"), std::string::npos);
  std::string magic = bytes;
  magic[1] = 'X';
  EXPECT_FALSE(read_npy(rewrite("magic.npy", magic), &a, &error));
  EXPECT_NE(error.find("magic"), std::string::npos);
  std::string dtype = bytes;
  dtype.replace(dtype.find("<f8"), 3, "<f4");
  EXPECT_FALSE(read_npy(rewrite("dtype.npy", dtype), &a, &error));
  EXPECT_NE(error.find("'descr'"), std::string::npos);
  std::string order = bytes;
  order.replace(order.find("False"), 5, "True ");
  EXPECT_FALSE(read_npy(rewrite("order.npy", order), &a, &error));
  EXPECT_NE(error.find("fortran_order"), std::string::npos);
  EXPECT_TRUE(a.shape.empty() && a.values.empty());
  EXPECT_FALSE(read_npy(dir + "/absent.npy", &a, &error));
  EXPECT_NE(error.find("absent.npy"), std::string::npos);
}

}  // namespace
}  // namespace gpsplace::io
