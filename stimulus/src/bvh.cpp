#include "ballistic/core/numbers.h"
#include "ballistic/stimulus/bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "ballistic/core/file_read.h"

namespace ballistic::stimulus {
namespace {

// A line-aware tokenizer over the HIERARCHY part; the MOTION rows are read line by line.
class Reader {
 public:
  Reader(std::string_view text, std::string_view name) : text_(text), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const { fail_at(line_, what); }
  [[noreturn]] void fail_at(int line, const std::string& what) const {
    throw BvhError(std::string(name_) + ":" + std::to_string(line) + ": " + what);
  }
  int line() const { return line_; }
  std::size_t remaining() const { return text_.size() - pos_; }

  // Next whitespace-separated token; empty at end of input.
  std::string_view token() {
    skip_space();
    std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view expect_token(std::string_view what) {
    std::string_view t = token();
    if (t.empty()) fail("unexpected end of file, expected " + std::string(what));
    return t;
  }
  void expect(std::string_view keyword) {
    std::string_view t = token();
    if (t == keyword) return;
    std::string message = "expected '";
    message.append(keyword).append("', found ");
    if (t.empty()) message.append("end of file");
    else message.append("'").append(t).append("'");
    fail(message);
  }
  double number(std::string_view what) { return parse_number(expect_token(what), what, line_); }
  int integer(std::string_view what) {
    std::string_view t = expect_token(what);
    int value = 0;
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc() || end != t.data() + t.size())
      fail("expected an integer for " + std::string(what) + ", found '" + std::string(t) + "'");
    return value;
  }
  double parse_number(std::string_view t, std::string_view what, int line) const {
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    const std::optional<double> read = core::parse_double(t);
    if (!read) fail_at(line, "expected a number for " + std::string(what) + ", found '" + std::string(t) + "'");
    const double value = *read;
    if (!std::isfinite(value)) fail_at(line, std::string(what) + " is not finite ('" + std::string(t) + "')");
    return value;
  }
  // The rest of the current line (after the last token), then moves to the next line.
  std::string_view rest_of_line() {
    std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view rest = text_.substr(start, pos_ - start);
    if (pos_ < text_.size()) { ++pos_; ++line_; }
    return rest;
  }
  bool at_end() { skip_space(); return pos_ >= text_.size(); }
  bool at_end_raw() const { return pos_ >= text_.size(); }

 private:
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  std::string_view name_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

Channel parse_channel(Reader& r, std::string_view t) {
  static constexpr std::string_view names[] = {"Xposition", "Yposition", "Zposition",
                                               "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (t == names[i]) return static_cast<Channel>(i);
  r.fail("unknown channel '" + std::string(t) + "'");
}

void parse_joint(Reader& r, Skeleton& sk, int parent, std::string name, double scale, bool end_site) {
  const int index = static_cast<int>(sk.joints.size());
  if (index > 4096) r.fail("more than 4096 joints");
  sk.joints.push_back(Joint{std::move(name), parent, {}, {}, sk.channel_count, end_site});
  r.expect("{");
  r.expect("OFFSET");
  glm::dvec3 offset;
  for (int k = 0; k < 3; ++k) offset[k] = r.number("OFFSET") * scale;
  sk.joints[index].offset = offset;
  if (end_site) { r.expect("}"); return; }

  r.expect("CHANNELS");
  const int line = r.line();
  const int n = r.integer("CHANNELS count");
  if (n < 0 || n > 6) r.fail_at(line, "CHANNELS count " + std::to_string(n) + " is not between 0 and 6");
  std::vector<Channel> channels;
  for (int k = 0; k < n; ++k) {
    Channel c = parse_channel(r, r.expect_token("a channel name"));
    for (Channel seen : channels)
      if (seen == c) r.fail("channel " + std::string(channel_name(c)) + " listed twice");
    channels.push_back(c);
  }
  sk.joints[index].channels = std::move(channels);
  sk.channel_count += n;

  for (;;) {
    std::string_view t = r.expect_token("JOINT, End Site or '}'");
    if (t == "}") break;
    if (t == "JOINT") {
      parse_joint(r, sk, index, std::string(r.expect_token("a joint name")), scale, false);
    } else if (t == "End") {
      r.expect("Site");
      parse_joint(r, sk, index, sk.joints[index].name + "/End", scale, true);
    } else {
      r.fail("expected JOINT, End Site or '}', found '" + std::string(t) + "'");
    }
  }
}

}  // namespace

Motion parse_bvh(std::string_view text, std::string_view name, const BvhReadOptions& options) {
  if (!(options.metres_per_unit > 0.0) || !std::isfinite(options.metres_per_unit))
    throw BvhError(std::string(name) + ": metres per unit must be a positive number");
  Reader r(text, name);
  if (r.at_end()) r.fail("empty file, expected HIERARCHY");
  r.expect("HIERARCHY");
  r.expect("ROOT");
  Motion m;
  m.metres_per_unit = options.metres_per_unit;
  parse_joint(r, m.skeleton, -1, std::string(r.expect_token("the root's name")), options.metres_per_unit, false);
  {
    std::string_view t = r.expect_token("MOTION");
    if (t == "ROOT") r.fail("more than one ROOT is not supported");
    if (t != "MOTION") r.fail("expected MOTION, found '" + std::string(t) + "'");
  }
  if (m.skeleton.channel_count == 0) r.fail("the skeleton has no channels");
  r.expect("Frames:");
  const int frames_line = r.line();
  const int frames = r.integer("Frames");
  if (frames <= 0) r.fail_at(frames_line, "Frames must be positive, found " + std::to_string(frames));
  r.expect("Frame");
  r.expect("Time:");
  const int time_line = r.line();
  const double frame_time = r.number("Frame Time");
  if (!(frame_time > 0.0)) r.fail_at(time_line, "Frame Time must be positive, found " + std::to_string(frame_time));
  if (frame_time > kMaxFrameTime) r.fail_at(time_line, "Frame Time " + std::to_string(frame_time) + " s: at most 1 s per frame");
  if (frames * frame_time > kMaxBvhSeconds)
    r.fail_at(frames_line, std::to_string(frames) + " frames of " + std::to_string(frame_time) + " s: more than the 600 s a motion may last");
  r.rest_of_line();  // end of the Frame Time line
  m.frame_time = frame_time;
  m.frames = frames;

  // Columns of translation channels, scaled to metres.
  const int cc = m.skeleton.channel_count;
  std::vector<bool> is_translation(cc, false);
  for (const Joint& j : m.skeleton.joints)
    for (std::size_t k = 0; k < j.channels.size(); ++k)
      is_translation[j.first_channel + k] = !is_rotation(j.channels[k]);

  // Frames grow as they are read: a value takes at least two bytes (a digit and a separator),
  // so a Frames count that the file cannot hold reserves no more than the file's size allows.
  const std::size_t claimed = static_cast<std::size_t>(frames) * cc;
  m.values.clear();
  m.values.reserve(std::min(claimed, r.remaining() / 2 + 1));
  int f = 0;
  while (f < frames) {
    if (r.at_end_raw()) r.fail("truncated: Frames says " + std::to_string(frames) + " but only " +
                               std::to_string(f) + " frame lines follow");
    const int line = r.line();
    std::string_view row = r.rest_of_line();
    if (row.find_first_not_of(" \t\r") == std::string_view::npos) continue;  // blank line
    int k = 0;
    std::size_t p = 0;
    for (;;) {
      p = row.find_first_not_of(" \t\r", p);
      if (p == std::string_view::npos) break;
      std::size_t e = row.find_first_of(" \t\r", p);
      if (e == std::string_view::npos) e = row.size();
      if (k >= cc)
        r.fail_at(line, "frame " + std::to_string(f) + " has more than " + std::to_string(cc) + " values");
      double v = r.parse_number(row.substr(p, e - p), "a channel value", line);
      m.values.push_back(is_translation[k] ? v * options.metres_per_unit : v);
      ++k;
      p = e;
    }
    if (k != cc)
      r.fail_at(line, "frame " + std::to_string(f) + " has " + std::to_string(k) + " values, the skeleton has " +
                          std::to_string(cc) + " channels");
    ++f;
  }
  while (!r.at_end_raw()) {
    const int line = r.line();
    std::string_view row = r.rest_of_line();
    if (row.find_first_not_of(" \t\r") != std::string_view::npos)
      r.fail_at(line, "more frame lines than Frames: " + std::to_string(frames));
  }
  return m;
}

Motion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  std::string text;
  try {
    text = core::read_regular_file(path, {kMaxBvhBytes, "a BVH file"});
  } catch (const std::runtime_error& e) {
    throw BvhError(e.what());
  }
  return parse_bvh(text, path.string(), options);
}

namespace {
void append_number(std::string& out, double v) {
  if (v == 0.0) v = 0.0;  // no "-0"
  out += core::shortest_text(v);
}

void format_joint(const Motion& m, int index, int depth, std::string& out) {
  const Joint& j = m.skeleton.joints[index];
  const std::string indent(depth, '\t');
  if (j.end_site) out += indent + "End Site\n";
  else out += indent + (j.parent < 0 ? "ROOT " : "JOINT ") + j.name + "\n";
  out += indent + "{\n" + indent + "\tOFFSET";
  for (int k = 0; k < 3; ++k) { out += ' '; append_number(out, j.offset[k] / m.metres_per_unit); }
  out += '\n';
  if (!j.end_site) {
    out += indent + "\tCHANNELS " + std::to_string(j.channels.size());
    for (Channel c : j.channels) { out += ' '; out += channel_name(c); }
    out += '\n';
    for (std::size_t c = index + 1; c < m.skeleton.joints.size(); ++c)
      if (m.skeleton.joints[c].parent == index) format_joint(m, static_cast<int>(c), depth + 1, out);
  }
  out += indent + "}\n";
}
}  // namespace

std::string format_bvh(const Motion& m) {
  std::string out = "HIERARCHY\n";
  if (!m.skeleton.joints.empty()) format_joint(m, 0, 0, out);
  out += "MOTION\nFrames: " + std::to_string(m.frames) + "\nFrame Time: ";
  append_number(out, m.frame_time);
  out += '\n';
  const int cc = m.skeleton.channel_count;
  std::vector<bool> is_translation(cc, false);
  for (const Joint& j : m.skeleton.joints)
    for (std::size_t k = 0; k < j.channels.size(); ++k)
      is_translation[j.first_channel + k] = !is_rotation(j.channels[k]);
  out.reserve(out.size() + static_cast<std::size_t>(m.frames) * cc * 12);
  for (int f = 0; f < m.frames; ++f) {
    auto row = m.frame(f);
    for (int k = 0; k < cc; ++k) {
      if (k) out += ' ';
      append_number(out, is_translation[k] ? row[k] / m.metres_per_unit : row[k]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace ballistic::stimulus
