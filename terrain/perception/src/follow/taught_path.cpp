// The `.tfpath` taught-path file: a line-oriented, versioned text format (documented in
// terrain/README.md, "Taught paths"), written atomically and read back with `file:line: error:`
// messages.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "terrafis/terrain/atomic_file.h"
#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

double TaughtSegment::HeadingAt(double distance) const {
  const double s = length > 0 ? std::clamp(distance / length, 0.0, 1.0) : 1.0;
  return heading_poly[0] + s * (heading_poly[1] + s * (heading_poly[2] + s * heading_poly[3]));
}

double TaughtPath::Length() const {
  double sum = 0;
  for (const auto& s : segments) sum += s.length;
  return sum;
}

namespace {

std::string Hex(const std::vector<std::uint8_t>& bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (std::uint8_t b : bytes) {
    out.push_back(kDigits[b >> 4]);
    out.push_back(kDigits[b & 15]);
  }
  return out;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Reads the file line by line; every failure names the line.
class Reader {
 public:
  Reader(const std::string& text, const std::string& source) : in_(text), source_(source) {}

  // Next non-empty, non-comment line split into words; false at the end of the text.
  bool Next(std::vector<std::string>* words) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      words->clear();
      std::string w;
      while (ls >> w) words->push_back(w);
      if (!words->empty()) return true;
    }
    ++line_;
    return false;
  }
  bool Fail(const std::string& message, std::string* error) const {
    if (error) *error = source_ + ":" + std::to_string(line_) + ": error: " + message;
    return false;
  }
  bool ParseDouble(const std::string& word, double* v, std::string* error) const {
    char* end = nullptr;
    *v = std::strtod(word.c_str(), &end);
    if (word.empty() || *end != '\0' || !std::isfinite(*v))
      return Fail("expected a number, got '" + word + "'", error);
    return true;
  }
  bool ParseInt(const std::string& word, int lo, int hi, int* v, std::string* error) const {
    char* end = nullptr;
    const long x = std::strtol(word.c_str(), &end, 10);
    if (word.empty() || *end != '\0' || x < lo || x > hi)
      return Fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got '" + word + "'",
                  error);
    *v = static_cast<int>(x);
    return true;
  }
  bool ParsePatch(const std::string& word, int size, std::vector<std::uint8_t>* patch,
                  std::string* error) const {
    if (static_cast<int>(word.size()) != 2 * size * size)
      return Fail("patch must have " + std::to_string(2 * size * size) + " hex digits, got " +
                      std::to_string(word.size()),
                  error);
    patch->resize(size * size);
    for (int i = 0; i < size * size; ++i) {
      const int hi = HexDigit(word[2 * i]), lo = HexDigit(word[2 * i + 1]);
      if (hi < 0 || lo < 0) return Fail("patch has a character that is not a hex digit", error);
      (*patch)[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    return true;
  }
  // "key value..." with the expected key and word count.
  bool Expect(const std::vector<std::string>& words, const std::string& key, std::size_t count,
              std::string* error) const {
    if (words[0] != key) return Fail("expected '" + key + "', got '" + words[0] + "'", error);
    if (words.size() != count)
      return Fail("'" + key + "' takes " + std::to_string(count - 1) + " value(s), got " +
                      std::to_string(words.size() - 1),
                  error);
    return true;
  }

 private:
  std::istringstream in_;
  std::string source_;
  int line_ = 0;
};

}  // namespace

std::string FormatTaughtPath(const TaughtPath& path) {
  std::ostringstream out;
  out << "tfpath " << TaughtPath::kFormatVersion << "\n";
  out << "# taught path for teach-and-replay (Chen & Birchfield 2009); see terrain/README.md\n";
  out << "image " << path.image_width << " " << path.image_height << "\n";
  out << "patch " << path.patch_size << "\n";
  out << "segments " << path.segments.size() << "\n";
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const auto& s = path.segments[i];
    out << "segment " << i << "\n";
    out << "length " << Number(s.length) << "\n";
    out << "heading_change " << Number(s.heading_change) << "\n";
    out << "max_heading_variation " << Number(s.max_heading_variation) << "\n";
    out << "speed " << Number(s.speed) << "\n";
    out << "before_milestone " << Number(s.before_distance) << " " << Number(s.before_heading)
        << "\n";
    out << "heading_poly";
    for (double c : s.heading_poly) out << " " << Number(c);
    out << "\n";
    out << "features " << s.features.size() << "\n";
    for (const auto& f : s.features) {
      out << "f " << Number(f.first_x) << " " << Number(f.first_y) << " " << Number(f.milestone_x)
          << " " << Number(f.milestone_y) << " " << Number(f.before_x) << " " << Hex(f.first_patch)
          << " " << Hex(f.milestone_patch) << "\n";
    }
  }
  out << "end\n";
  return out.str();
}

bool ParseTaughtPath(const std::string& text, const std::string& source, TaughtPath* path,
                     std::string* error) {
  Reader r(text, source);
  std::vector<std::string> w;
  TaughtPath p;
  if (!r.Next(&w)) return r.Fail("empty file: expected 'tfpath 2'", error);
  if (w[0] != "tfpath") return r.Fail("not a taught path: expected 'tfpath 2'", error);
  int version = 0;
  if (!r.Expect(w, "tfpath", 2, error) || !r.ParseInt(w[1], 0, 1 << 30, &version, error))
    return false;
  if (version != TaughtPath::kFormatVersion)
    return r.Fail("unsupported tfpath version " + w[1] + " (this build reads version " +
                      std::to_string(TaughtPath::kFormatVersion) + ")",
                  error);
  if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'image'", error);
  if (!r.Expect(w, "image", 3, error) || !r.ParseInt(w[1], 1, 100000, &p.image_width, error) ||
      !r.ParseInt(w[2], 1, 100000, &p.image_height, error))
    return false;
  if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'patch'", error);
  if (!r.Expect(w, "patch", 2, error) || !r.ParseInt(w[1], 3, 63, &p.patch_size, error))
    return false;
  if (p.patch_size % 2 == 0) return r.Fail("patch size must be odd", error);
  int count = 0;
  if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'segments'", error);
  if (!r.Expect(w, "segments", 2, error) || !r.ParseInt(w[1], 0, 1000000, &count, error))
    return false;
  for (int i = 0; i < count; ++i) {
    TaughtSegment s;
    int index = 0;
    if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'segment'", error);
    if (!r.Expect(w, "segment", 2, error) || !r.ParseInt(w[1], 0, 1000000, &index, error))
      return false;
    if (index != i)
      return r.Fail("segments must be numbered in order: expected " + std::to_string(i), error);
    const std::pair<const char*, double*> scalars[] = {
        {"length", &s.length},
        {"heading_change", &s.heading_change},
        {"max_heading_variation", &s.max_heading_variation},
        {"speed", &s.speed}};
    for (const auto& [key, value] : scalars) {
      if (!r.Next(&w))
        return r.Fail(std::string("unexpected end of file: expected '") + key + "'", error);
      if (!r.Expect(w, key, 2, error) || !r.ParseDouble(w[1], value, error)) return false;
    }
    if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'before_milestone'", error);
    if (!r.Expect(w, "before_milestone", 3, error) ||
        !r.ParseDouble(w[1], &s.before_distance, error) ||
        !r.ParseDouble(w[2], &s.before_heading, error))
      return false;
    if (s.length < 0 || s.speed < 0 || s.max_heading_variation < 0 || s.before_distance < 0)
      return r.Fail(
          "length, speed, max_heading_variation and the before_milestone distance must not be "
          "negative",
          error);
    if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'heading_poly'", error);
    if (!r.Expect(w, "heading_poly", 5, error)) return false;
    for (int k = 0; k < 4; ++k)
      if (!r.ParseDouble(w[1 + k], &s.heading_poly[k], error)) return false;
    int features = 0;
    if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'features'", error);
    if (!r.Expect(w, "features", 2, error) || !r.ParseInt(w[1], 0, 100000, &features, error))
      return false;
    for (int k = 0; k < features; ++k) {
      TaughtFeature f;
      if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'f'", error);
      if (!r.Expect(w, "f", 8, error) || !r.ParseDouble(w[1], &f.first_x, error) ||
          !r.ParseDouble(w[2], &f.first_y, error) || !r.ParseDouble(w[3], &f.milestone_x, error) ||
          !r.ParseDouble(w[4], &f.milestone_y, error) || !r.ParseDouble(w[5], &f.before_x, error) ||
          !r.ParsePatch(w[6], p.patch_size, &f.first_patch, error) ||
          !r.ParsePatch(w[7], p.patch_size, &f.milestone_patch, error))
        return false;
      s.features.push_back(std::move(f));
    }
    p.segments.push_back(std::move(s));
  }
  if (!r.Next(&w)) return r.Fail("unexpected end of file: expected 'end'", error);
  if (w.size() != 1 || w[0] != "end") return r.Fail("expected 'end', got '" + w[0] + "'", error);
  if (r.Next(&w)) return r.Fail("unexpected text after 'end'", error);
  *path = std::move(p);
  return true;
}

bool SaveTaughtPath(const TaughtPath& path, const std::string& file, std::string* error) {
  return WriteFileAtomically(file, FormatTaughtPath(path), error);
}

bool LoadTaughtPath(const std::string& file, TaughtPath* path, std::string* error) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (error) *error = file + ": cannot open";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseTaughtPath(text.str(), file, path, error);
}

}  // namespace terrafis::terrain
