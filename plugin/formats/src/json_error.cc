#include "bigrasp/plugin/internal/json_error.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

namespace bigrasp::plugin::internal {
namespace {

using json = nlohmann::json;

// Follows the SAX events up to the error, keeping the path of objects and arrays being read.
class ErrorLocator : public nlohmann::json_sax<json> {
 public:
  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t&) override { return Value(); }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override {
    Value();
    path_.push_back({true, 0, ""});
    return true;
  }
  bool key(string_t& k) override {
    path_.back().key = k;
    return true;
  }
  bool end_object() override {
    path_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    Value();
    path_.push_back({false, -1, ""});
    return true;
  }
  bool end_array() override {
    path_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception&) override {
    position_ = position;
    failed_ = true;
    return false;
  }

  bool failed() const { return failed_; }
  std::size_t position() const { return position_; }
  // The field being read when the error struck, e.g. "contacts[1].normal[2]". The value that
  // failed never reached a callback, so in the innermost array it is the one after the last
  // value seen (outer arrays counted the nested array when it started).
  std::string Field() const {
    std::string out;
    for (size_t i = 0; i < path_.size(); ++i) {
      const Level& l = path_[i];
      if (l.is_object) {
        if (!l.key.empty()) out = out.empty() ? l.key : out + "." + l.key;
      } else {
        const long long index = i + 1 == path_.size() ? l.index + 1 : l.index;
        if (index >= 0) out += "[" + std::to_string(index) + "]";
      }
    }
    return out;
  }

 private:
  struct Level {
    bool is_object = false;
    long long index = -1;  // arrays: index of the current element
    std::string key;       // objects: the current member
  };
  bool Value() {
    if (!path_.empty() && !path_.back().is_object) ++path_.back().index;
    return true;
  }
  std::vector<Level> path_;
  std::size_t position_ = 0;
  bool failed_ = false;
};

// json's message without "[json.exception.parse_error.101] " and "parse error at line L,
// column C: ": the location is reported separately.
std::string Reason(std::string what) {
  const size_t close = what.find("] ");
  if (close != std::string::npos) what = what.substr(close + 2);
  const std::string prefix = "parse error at ";
  if (what.rfind(prefix, 0) == 0) {
    const size_t colon = what.find(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
  }
  return what;
}

}  // namespace

JsonErrorSite LocateJsonError(const std::string& text, const std::string& what) {
  JsonErrorSite site;
  site.reason = Reason(what);
  ErrorLocator locator;
  json::sax_parse(text, &locator, json::input_format_t::json, /*strict=*/true);
  if (!locator.failed()) return site;  // not expected: json::parse failed on the same text
  site.field = locator.Field();
  const std::size_t end = std::min(locator.position(), text.size());
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++site.line;
      line_start = i + 1;
    }
  }
  site.column = end - line_start;
  return site;
}

}  // namespace bigrasp::plugin::internal
