// SPDX-License-Identifier: GPL-3.0-or-later
// Raw volume + JSON sidecar: `scene.raw` holds the samples only (x fastest, no header, so
// numpy.fromfile / ParaView's raw image reader / any tool can load it), `scene.raw.json` says
// what they are:
//   {"format": "libvox-raw", "version": 1, "dims": [nx, ny, nz], "type": "uint8"|"uint16",
//    "endian": "little"|"big", "order": "x-fastest", "origin": [x, y, z], "voxel_size": h,
//    "labels": "object-id"|"class"}
// Required: dims, type. Defaults: endian little, origin (0,0,0), voxel_size 1, labels
// object-id. Unknown keys are an error (a typo must not pass silently).
#include <cmath>
#include <map>
#include <variant>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"

namespace vox::detail {

namespace {

/// A JSON value of the sidecar: string, number, or array of numbers.
struct JsonValue {
  enum Kind { String, Number, Array, Other } kind = Other;
  std::string text;
  double number = 0;
  std::vector<double> numbers;
  bool numbers_only = true;
};

class JsonParser {
 public:
  JsonParser(std::string_view t, const Reporter& fail) : m_t(t), m_fail(fail) {}

  std::map<std::string, JsonValue> top_object() {
    skip();
    expect('{');
    std::map<std::string, JsonValue> out;
    skip();
    if (peek() == '}') {
      ++m_p;
    } else {
      while (true) {
        skip();
        const std::string key = string();
        skip();
        expect(':');
        if (out.count(key)) m_fail.io("duplicate key \"" + key + "\"");
        out[key] = value(1);
        skip();
        if (peek() == ',') {
          ++m_p;
          continue;
        }
        expect('}');
        break;
      }
    }
    skip();
    if (m_p != m_t.size()) m_fail.io("unexpected text after the JSON object");
    return out;
  }

 private:
  char peek() const { return m_p < m_t.size() ? m_t[m_p] : '\0'; }
  void skip() {
    while (m_p < m_t.size() &&
           (m_t[m_p] == ' ' || m_t[m_p] == '\t' || m_t[m_p] == '\n' || m_t[m_p] == '\r'))
      ++m_p;
  }
  void expect(char c) {
    if (peek() != c || m_p >= m_t.size())
      m_fail.io(std::string("malformed JSON: expected '") + c + "' at byte " + std::to_string(m_p));
    ++m_p;
  }
  std::string string() {
    expect('"');
    std::string s;
    while (true) {
      if (m_p >= m_t.size()) m_fail.io("malformed JSON: unterminated string");
      const char c = m_t[m_p++];
      if (c == '"') return s;
      if (static_cast<unsigned char>(c) < 0x20)
        m_fail.io("malformed JSON: control byte in a string");
      if (c != '\\') {
        s += c;
        continue;
      }
      if (m_p >= m_t.size()) m_fail.io("malformed JSON: unterminated string");
      const char e = m_t[m_p++];
      switch (e) {
        case '"':
          s += '"';
          break;
        case '\\':
          s += '\\';
          break;
        case '/':
          s += '/';
          break;
        case 'b':
          s += '\b';
          break;
        case 'f':
          s += '\f';
          break;
        case 'n':
          s += '\n';
          break;
        case 'r':
          s += '\r';
          break;
        case 't':
          s += '\t';
          break;
        case 'u':
          for (int k = 0; k < 4; ++k)
            if (m_p >= m_t.size() || !std::isxdigit(static_cast<unsigned char>(m_t[m_p++])))
              m_fail.io("malformed JSON: bad \\u escape");
          s += '?';
          break;
        default:
          m_fail.io("malformed JSON: bad escape");
      }
    }
  }
  double number() {
    const std::size_t b = m_p;
    while (m_p < m_t.size() &&
           (std::isdigit(static_cast<unsigned char>(m_t[m_p])) || m_t[m_p] == '-' ||
            m_t[m_p] == '+' || m_t[m_p] == '.' || m_t[m_p] == 'e' || m_t[m_p] == 'E'))
      ++m_p;
    double x = 0;
    if (!parse_double(m_t.substr(b, m_p - b), x))
      m_fail.io("malformed JSON number " + printable(m_t.substr(b, m_p - b)));
    return x;
  }
  JsonValue value(int depth) {
    if (depth > 8) m_fail.io("JSON nested too deeply");
    skip();
    JsonValue v;
    const char c = peek();
    if (c == '"') {
      v.kind = JsonValue::String;
      v.text = string();
    } else if (c == '[') {
      ++m_p;
      v.kind = JsonValue::Array;
      skip();
      if (peek() == ']') {
        ++m_p;
        return v;
      }
      while (true) {
        JsonValue e = value(depth + 1);
        if (e.kind == JsonValue::Number)
          v.numbers.push_back(e.number);
        else
          v.numbers_only = false;
        if (v.numbers.size() > 64) m_fail.io("JSON array too long");
        skip();
        if (peek() == ',') {
          ++m_p;
          continue;
        }
        expect(']');
        break;
      }
    } else if (c == '{') {
      ++m_p;
      skip();
      if (peek() == '}') {
        ++m_p;
        return v;
      }
      while (true) {
        skip();
        string();
        skip();
        expect(':');
        value(depth + 1);
        skip();
        if (peek() == ',') {
          ++m_p;
          continue;
        }
        expect('}');
        break;
      }
    } else if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) {
      v.kind = JsonValue::Number;
      v.number = number();
    } else {
      for (const char* word : {"true", "false", "null"}) {
        const std::string_view w(word);
        if (m_t.substr(m_p, w.size()) == w) {
          m_p += w.size();
          return v;
        }
      }
      m_fail.io("malformed JSON value at byte " + std::to_string(m_p));
    }
    return v;
  }

  std::string_view m_t;
  const Reporter& m_fail;
  std::size_t m_p = 0;
};

}  // namespace

std::string format_raw(const VoxelValues& v, std::string& sidecar, const Reporter& fail) {
  (void)fail;
  const GridSpec& s = v.spec;
  const bool wide = max_value(v) > 255;
  sidecar = "{\n  \"format\": \"libvox-raw\",\n  \"version\": 1,\n  \"dims\": [" +
            std::to_string(s.dims[0]) + ", " + std::to_string(s.dims[1]) + ", " +
            std::to_string(s.dims[2]) + "],\n  \"type\": \"" + (wide ? "uint16" : "uint8") +
            "\",\n  \"endian\": \"little\",\n  \"order\": \"x-fastest\",\n  \"origin\": [";
  for (int a = 0; a < 3; ++a) {
    if (a) sidecar += ", ";
    append_double(sidecar, s.origin[a]);
  }
  sidecar += "],\n  \"voxel_size\": ";
  append_double(sidecar, s.h);
  sidecar += std::string(",\n  \"labels\": \"") + labels_name(v.labels) + "\"\n}\n";
  std::string bytes;
  bytes.reserve(v.values.size() * (wide ? 2 : 1));
  for (std::uint16_t x : v.values) {
    if (wide)
      put_le<std::uint16_t>(bytes, x);
    else
      bytes.push_back(static_cast<char>(x));
  }
  return bytes;
}

VoxelValues parse_raw(std::string_view data, std::string_view sidecar, const Reporter& fail) {
  auto bad = [&](const std::string& what) { fail.io("header (.raw.json): " + what); };
  std::map<std::string, JsonValue> j;
  try {
    j = JsonParser(sidecar, fail).top_object();
  } catch (const IoError& e) {
    const std::string m = e.what();
    bad(m.substr(std::min(m.size(), fail.path.string().size() + 2)));
  }
  for (const auto& [k, v] : j)
    if (k != "format" && k != "version" && k != "dims" && k != "type" && k != "endian" &&
        k != "order" && k != "origin" && k != "voxel_size" && k != "labels")
      bad("unknown key \"" + k + "\"");
  auto str = [&](const char* k, const char* dflt) -> std::string {
    if (!j.count(k)) {
      if (!dflt) bad(std::string("missing key \"") + k + "\"");
      return dflt;
    }
    if (j[k].kind != JsonValue::String) bad(std::string("\"") + k + "\" must be a string");
    return j[k].text;
  };
  auto vec3 = [&](const char* k, double out[3]) {
    const JsonValue& v = j[k];
    if (v.kind != JsonValue::Array || !v.numbers_only || v.numbers.size() != 3)
      bad(std::string("\"") + k + "\" must be an array of three numbers");
    for (int a = 0; a < 3; ++a) out[a] = v.numbers[a];
  };
  if (str("format", "libvox-raw") != "libvox-raw") bad("\"format\" must be \"libvox-raw\"");
  if (j.count("version") && (j["version"].kind != JsonValue::Number || j["version"].number != 1))
    bad("unsupported \"version\" (expected 1)");
  if (str("order", "x-fastest") != "x-fastest") bad("\"order\" must be \"x-fastest\"");
  if (!j.count("dims")) bad("missing key \"dims\"");
  double d[3];
  vec3("dims", d);
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) {
    if (d[a] != std::floor(d[a]) || d[a] < 1 || d[a] > 2147483647.0)
      bad("\"dims\" must be positive integers");
    dims[a] = static_cast<std::int64_t>(d[a]);
  }
  const std::uint64_t total = check_dims(dims, fail);
  const std::string type = str("type", nullptr);
  int bytes = 0;
  if (type == "uint8")
    bytes = 1;
  else if (type == "uint16")
    bytes = 2;
  else
    bad("unsupported \"type\" " + printable(type) + " (uint8 or uint16)");
  const std::string endian = str("endian", "little");
  if (endian != "little" && endian != "big") bad("\"endian\" must be \"little\" or \"big\"");
  VoxelValues out;
  if (!parse_labels_name(str("labels", "object-id"), out.labels))
    bad("\"labels\" must be \"object-id\" or \"class\"");
  for (int a = 0; a < 3; ++a) out.spec.dims[a] = static_cast<int>(dims[a]);
  if (j.count("origin")) {
    double o[3];
    vec3("origin", o);
    out.spec.origin = Vec3(o[0], o[1], o[2]);
  }
  if (j.count("voxel_size")) {
    if (j["voxel_size"].kind != JsonValue::Number || !(j["voxel_size"].number > 0))
      bad("\"voxel_size\" must be a positive number");
    out.spec.h = j["voxel_size"].number;
  }
  const std::uint64_t nbytes = total * static_cast<std::uint64_t>(bytes);
  if (data.size() < nbytes)
    fail.io("truncated data: " + std::to_string(data.size()) + " of " + std::to_string(nbytes) +
            " bytes");
  if (data.size() > nbytes)
    fail.io(std::to_string(data.size() - nbytes) + " unexpected bytes after the data");
  out.values.resize(total);
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  for (std::uint64_t n = 0; n < total; ++n)
    out.values[n] = static_cast<std::uint16_t>(get_uint(p + n * bytes, bytes, endian == "big"));
  return out;
}

}  // namespace vox::detail
