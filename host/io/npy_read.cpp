#include "npy_read.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

namespace gpsplace::io {
namespace {

bool refuse(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

// The value text of `key` in the header dict ("'descr': '<f8', ..."), or "" if absent.
std::string dict_value(const std::string& header, const std::string& key) {
  const std::string quoted = "'" + key + "':";
  const std::size_t at = header.find(quoted);
  if (at == std::string::npos) return "";
  std::size_t begin = at + quoted.size();
  while (begin < header.size() && header[begin] == ' ') ++begin;
  if (begin >= header.size()) return "";
  const char open = header[begin];
  const char close = open == '(' ? ')' : open == '\'' ? '\'' : ',';
  const std::size_t end = header.find(close, begin + 1);
  if (end == std::string::npos) return "";
  return header.substr(begin, end - begin + (close == ',' ? 0 : 1));
}

bool parse_shape(const std::string& tuple, std::vector<std::size_t>* shape) {
  if (tuple.size() < 2 || tuple.front() != '(' || tuple.back() != ')') return false;
  shape->clear();
  std::size_t i = 1;
  while (i + 1 < tuple.size()) {
    while (i + 1 < tuple.size() && (tuple[i] == ' ' || tuple[i] == ',')) ++i;
    if (i + 1 >= tuple.size()) break;
    std::size_t v = 0;
    bool digits = false;
    while (i + 1 < tuple.size() && tuple[i] >= '0' && tuple[i] <= '9') {
      v = v * 10 + static_cast<std::size_t>(tuple[i] - '0');
      digits = true;
      ++i;
    }
    if (!digits) return false;
    shape->push_back(v);
  }
  return true;
}

}  // namespace

std::size_t NpyArray::count() const {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

bool read_npy(const std::string& path, NpyArray* out, std::string* error) {
  if (out == nullptr) return refuse(error, path + ": no array to read into");
  *out = NpyArray{};
  std::ifstream in(path, std::ios::binary);
  if (!in) return refuse(error, path + ": cannot open");
  const std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < 10 || std::memcmp(file.data(), "\x93NUMPY", 6) != 0) {
    return refuse(error, path + ": not a .npy file (bad magic in bytes 0-5)");
  }
  if (file[6] != 1 || file[7] != 0) return refuse(error, path + ": .npy version is not 1.0 (bytes 6-7)");
  const std::size_t header_bytes =
      static_cast<unsigned char>(file[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(file[9])) << 8);
  if (file.size() < 10 + header_bytes) return refuse(error, path + ": header runs past the end of the file");
  const std::string header(file.data() + 10, header_bytes);
  const std::string descr = dict_value(header, "descr");
  if (descr != "'<f8'" && descr != "'|u1'") {
    return refuse(error, path + ": header field 'descr' is " + (descr.empty() ? "missing" : descr) +
                           ", expected '<f8' or '|u1'");
  }
  const std::string order = dict_value(header, "fortran_order");
  if (order != "False") return refuse(error, path + ": header field 'fortran_order' is not False");
  NpyArray a;
  if (!parse_shape(dict_value(header, "shape"), &a.shape)) {
    return refuse(error, path + ": header field 'shape' is not a tuple of sizes");
  }
  a.is_bytes = descr == "'|u1'";
  const std::size_t element = a.is_bytes ? 1 : 8;
  const std::size_t payload = file.size() - 10 - header_bytes;
  if (payload != a.count() * element) {
    return refuse(error, path + ": " + std::to_string(payload) + " data bytes, the shape needs " +
                           std::to_string(a.count() * element));
  }
  const char* data = file.data() + 10 + header_bytes;
  if (a.is_bytes) {
    a.bytes.assign(reinterpret_cast<const std::uint8_t*>(data), reinterpret_cast<const std::uint8_t*>(data) + payload);
  } else {
    a.values.resize(a.count());
    for (std::size_t i = 0; i < a.count(); ++i) {
      std::uint64_t bits = 0;
      for (int b = 0; b < 8; ++b) bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[8 * i + b])) << (8 * b);
      std::memcpy(&a.values[i], &bits, sizeof bits);
    }
  }
  *out = std::move(a);
  return true;
}

}  // namespace gpsplace::io
