#include "scene/json_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.hpp"

namespace radfmm {

namespace {

// Follows nlohmann's parse callbacks to know the JSON path being read, so that
// a syntax error or an overflowing number can say where it is, and rejects
// duplicate keys (nlohmann would silently keep the last one).
class PathTracker {
 public:
  explicit PathTracker(const std::string& sourceName) : sourceName_(sourceName) {}

  void onEvent(nlohmann::json::parse_event_t event, const nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
        elementStarts();
        frames_.push_back(Frame{});
        break;
      case Event::array_start:
        elementStarts();
        frames_.push_back(Frame{.isArray = true, .index = -1, .key = {}, .keys = {}});
        break;
      case Event::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw InputError(
              fmt::format("{}: {}: duplicate key '{}'", sourceName_, path(false), top.key));
        }
        break;
      }
      case Event::value:
        elementStarts();
        break;
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        break;
    }
  }

  // The path of the value being read. `pending`: the error is in the element
  // after the last one an array reported (a number that failed to convert).
  std::string path(bool pending) const {
    std::string out;
    for (std::size_t k = 0; k < frames_.size(); ++k) {
      const Frame& f = frames_[k];
      const bool innermost = k + 1 == frames_.size();
      if (f.isArray) {
        out +=
            fmt::format("[{}]", std::max<long long>(0, f.index + (pending && innermost ? 1 : 0)));
      } else if (!f.key.empty()) {
        if (!out.empty()) out += '.';
        out += f.key;
      }
    }
    return out;
  }

 private:
  struct Frame {
    bool isArray = false;
    long long index = -1;  // last element started, in an array
    std::string key;       // last key read, in an object
    std::set<std::string> keys;
  };

  void elementStarts() {
    if (!frames_.empty() && frames_.back().isArray) ++frames_.back().index;
  }

  const std::string& sourceName_;
  std::vector<Frame> frames_;
};

// nlohmann prefixes what() with "[json.exception.parse_error.101] ".
std::string withoutExceptionTag(const std::string& what) {
  const auto close = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && close != std::string::npos
             ? what.substr(close + 2)
             : what;
}

std::string withColon(const std::string& path) { return path.empty() ? "" : path + ": "; }

// Short text of a value for "got ..." in messages.
std::string shortDump(const nlohmann::json& value) {
  constexpr std::size_t kMaxShown = 40;
  std::string s = value.dump();
  if (s.size() > kMaxShown) s = s.substr(0, kMaxShown) + "...";
  return s;
}

}  // namespace

nlohmann::json parseJsonText(const std::string& text, const std::string& sourceName) {
  PathTracker tracker(sourceName);
  const nlohmann::json::parser_callback_t callback =
      [&tracker](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        tracker.onEvent(event, parsed);
        return true;
      };
  try {
    return nlohmann::json::parse(text, callback);
  } catch (const nlohmann::json::parse_error& e) {
    // The message already holds the line and column; the byte helps editors.
    throw InputError(fmt::format("{}: {}invalid JSON: {} (byte {})", sourceName,
                                 withColon(tracker.path(false)), withoutExceptionTag(e.what()),
                                 e.byte));
  } catch (const nlohmann::json::out_of_range& e) {
    // Thrown for numbers such as 1e999 that overflow a double.
    throw InputError(fmt::format("{}: {}{}: not a finite number", sourceName,
                                 withColon(tracker.path(true)), withoutExceptionTag(e.what())));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: {}invalid JSON: {}", sourceName,
                                 withColon(tracker.path(false)), withoutExceptionTag(e.what())));
  }
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

std::string suggestWord(std::string_view word, std::initializer_list<std::string_view> valid) {
  // A typo: one word a prefix of the other ("fov" for "fov_deg"), else within
  // a third of the longer word's length, and at least two edits, of it
  constexpr std::size_t kMinTypoEdits = 2;
  const auto isPrefix = [](std::string_view p, std::string_view w) {
    return !p.empty() && w.substr(0, p.size()) == p;
  };
  for (const std::string_view v : valid) {
    if (isPrefix(word, v) || isPrefix(v, word)) return fmt::format(" (did you mean '{}'?)", v);
  }
  std::string_view best;
  std::size_t bestDistance = std::string_view::npos;
  for (const std::string_view v : valid) {
    const std::size_t d = editDistance(word, v);
    if (d < bestDistance) {
      best = v;
      bestDistance = d;
    }
  }
  if (!best.empty() &&
      bestDistance <= std::max(kMinTypoEdits, std::max(word.size(), best.size()) / 3)) {
    return fmt::format(" (did you mean '{}'?)", best);
  }
  std::string list;
  for (const std::string_view v : valid) {
    if (!list.empty()) list += ", ";
    list += v;
  }
  return fmt::format(" (valid: {})", list);
}

JsonField::JsonField(const nlohmann::json& value, std::string path, std::string sourceName)
    : value_(&value), path_(std::move(path)), sourceName_(std::move(sourceName)) {}

void JsonField::fail(const std::string& problem) const {
  throw InputError(fmt::format("{}: {}{}", sourceName_, withColon(path_), problem));
}

std::string JsonField::typeName() const {
  if (value_->is_number()) return "a number";
  if (value_->is_string()) return fmt::format("the string {}", shortDump(*value_));
  if (value_->is_boolean()) return fmt::format("{}", shortDump(*value_));
  if (value_->is_null()) return "null";
  if (value_->is_array()) return fmt::format("an array of {}", value_->size());
  return "an object";
}

bool JsonField::has(const std::string& key) const {
  return value_->is_object() && value_->contains(key);
}

JsonField JsonField::at(const std::string& key) const {
  if (!value_->is_object()) fail(fmt::format("expected an object, got {}", typeName()));
  if (!value_->contains(key)) fail(fmt::format("missing required key '{}'", key));
  return JsonField(value_->at(key), path_.empty() ? key : path_ + "." + key, sourceName_);
}

std::optional<JsonField> JsonField::find(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return at(key);
}

void JsonField::requireObject(std::initializer_list<std::string_view> allowed) const {
  if (!value_->is_object()) fail(fmt::format("expected an object, got {}", typeName()));
  for (const auto& item : value_->items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
      fail(fmt::format("unknown key '{}'{}", item.key(), suggestWord(item.key(), allowed)));
    }
  }
}

std::vector<JsonField> JsonField::array() const {
  if (!value_->is_array()) fail(fmt::format("expected an array, got {}", typeName()));
  std::vector<JsonField> out;
  out.reserve(value_->size());
  for (std::size_t i = 0; i < value_->size(); ++i) {
    out.emplace_back((*value_)[i], fmt::format("{}[{}]", path_, i), sourceName_);
  }
  return out;
}

std::vector<JsonField> JsonField::array(std::size_t size) const {
  if (!value_->is_array() || value_->size() != size) {
    fail(fmt::format("expected an array of {}, got {}", size, typeName()));
  }
  return array();
}

double JsonField::number() const {
  if (!value_->is_number()) fail(fmt::format("expected a number, got {}", typeName()));
  const double x = value_->get<double>();
  if (!std::isfinite(x)) fail("not a finite number");
  return x;
}

double JsonField::positive() const {
  const double x = number();
  if (!(x > 0.0)) fail(fmt::format("must be > 0, got {}", x));
  return x;
}

long long JsonField::integer() const {
  // Doubles hold every integer up to 2^53 exactly; beyond, "integer" is moot
  constexpr double kLargestExactInteger = 9007199254740992.0;
  const double x = number();
  if (x != std::floor(x) || std::abs(x) > kLargestExactInteger) {
    fail(fmt::format("expected an integer, got {}", value_->dump()));
  }
  return static_cast<long long>(x);
}

bool JsonField::boolean() const {
  if (!value_->is_boolean()) fail(fmt::format("expected true or false, got {}", typeName()));
  return value_->get<bool>();
}

std::string JsonField::string() const {
  if (!value_->is_string()) fail(fmt::format("expected a string, got {}", typeName()));
  return value_->get<std::string>();
}

Vec3 JsonField::vec3() const {
  const std::vector<JsonField> xs = array(3);
  return Vec3(xs[0].number(), xs[1].number(), xs[2].number());
}

Eigen::Matrix<double, 3, 4> JsonField::matrix3x4() const {
  constexpr std::size_t kRows = 3, kCols = 4;
  const std::string expected =
      "expected a 3x4 matrix, [[a,b,c,d],[e,f,g,h],[i,j,k,l]] or 12 numbers, got ";
  if (!value_->is_array()) fail(expected + typeName());
  const std::vector<JsonField> items = array();
  if (items.size() != kRows * kCols && items.size() != kRows) fail(expected + typeName());
  Eigen::Matrix<double, 3, 4> m;
  if (items.size() == kRows * kCols) {
    for (std::size_t k = 0; k < items.size(); ++k) m(k / kCols, k % kCols) = items[k].number();
  } else {
    for (std::size_t r = 0; r < kRows; ++r) {
      const std::vector<JsonField> row = items[r].array(kCols);
      for (std::size_t c = 0; c < kCols; ++c) m(r, c) = row[c].number();
    }
  }
  return m;
}

}  // namespace radfmm
