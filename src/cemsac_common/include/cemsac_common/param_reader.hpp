// One strict reader of a node's private parameters, used by every node of the workspace (the
// trainer, the evaluator, the env server, its view and state_view), so that a wrong type, a value
// out of range and an unknown key are refused the same way and in the same words everywhere:
//
//   parameter ~num_envs is a string ('abc') but must be an integer (the number of env slots, 1..1024)
//   parameter ~num_envs must be in [1, 1024], got 0
//   unknown parameter ~num_env (did you mean ~num_envs?): env_server reads ~env, ~num_envs, ...
//
// NodeHandle::param() and getParam(key, int&) would turn "abc" into the default, 2.5 into 3 and
// "maybe" into the default, all silently; a wrong type is the user's mistake and must be named.
//
// No ROS here: the reader works on ParamValue, a copy of a parameter's XmlRpc value, taken from a
// ParamSource. ros_param_source.hpp is the source over a ros::NodeHandle; the test uses a map.
// Every getter throws std::invalid_argument; the nodes' main() logs it and exits 1.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace cemsac::common {

// A parameter's value as the ROS master holds it (XmlRpc's types; XmlRpc integers are 32-bit).
struct ParamValue {
  enum class Type { kBoolean, kInt, kDouble, kString, kList, kDictionary, kOther };
  Type type = Type::kOther;
  bool boolean = false;
  int64_t integer = 0;
  double real = 0;
  std::string text;
  std::vector<ParamValue> items;                            // kList
  std::vector<std::pair<std::string, ParamValue>> members;  // kDictionary

  static ParamValue ofBool(bool b) {
    ParamValue v;
    v.type = Type::kBoolean;
    v.boolean = b;
    return v;
  }
  static ParamValue ofInt(int64_t i) {
    ParamValue v;
    v.type = Type::kInt;
    v.integer = i;
    return v;
  }
  static ParamValue ofDouble(double d) {
    ParamValue v;
    v.type = Type::kDouble;
    v.real = d;
    return v;
  }
  static ParamValue ofString(std::string s) {
    ParamValue v;
    v.type = Type::kString;
    v.text = std::move(s);
    return v;
  }
  static ParamValue ofList(std::vector<ParamValue> items) {
    ParamValue v;
    v.type = Type::kList;
    v.items = std::move(items);
    return v;
  }
  static ParamValue ofDictionary(std::vector<std::pair<std::string, ParamValue>> members) {
    ParamValue v;
    v.type = Type::kDictionary;
    v.members = std::move(members);
    return v;
  }
};

// How a value's type is named in the messages ("a string", "a number", ...).
inline const char* paramTypeName(const ParamValue& v) {
  switch (v.type) {
    case ParamValue::Type::kBoolean:
      return "a boolean";
    case ParamValue::Type::kInt:
      return "an integer";
    case ParamValue::Type::kDouble:
      return "a number";
    case ParamValue::Type::kString:
      return "a string";
    case ParamValue::Type::kList:
      return "a list";
    case ParamValue::Type::kDictionary:
      return "a dictionary";
    default:
      return "an unsupported value";
  }
}

// A number as the messages show it: an integer in full, a real in %g (2.5, 1e-05, inf).
inline std::string paramNumberText(double d) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", d);
  return buf;
}
inline std::string paramNumberText(int64_t i) { return std::to_string(i); }
inline std::string paramNumberText(int i) { return std::to_string(i); }

namespace detail {

inline std::string fullText(const ParamValue& v) {
  switch (v.type) {
    case ParamValue::Type::kBoolean:
      return v.boolean ? "true" : "false";
    case ParamValue::Type::kInt:
      return paramNumberText(v.integer);
    case ParamValue::Type::kDouble:
      return paramNumberText(v.real);
    case ParamValue::Type::kString:
      return "'" + v.text + "'";
    case ParamValue::Type::kList: {
      std::string s = "[";
      for (size_t i = 0; i < v.items.size(); ++i) s += (i ? ", " : "") + fullText(v.items[i]);
      return s + "]";
    }
    case ParamValue::Type::kDictionary: {
      std::string s = "{";
      for (size_t i = 0; i < v.members.size(); ++i) {
        s += (i ? ", " : "") + v.members[i].first + ": " + fullText(v.members[i].second);
      }
      return s + "}";
    }
    default:
      return "?";
  }
}

// Edit distance, for the "did you mean" of an unknown key.
inline size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

[[noreturn]] inline void outOfRange(const std::string& key, const std::string& requirement, const std::string& got,
                                    const std::string& note) {
  throw std::invalid_argument("parameter ~" + key + " must be " + requirement + ", got " + got +
                              (note.empty() ? "" : " (" + note + ")"));
}

template <class T>
struct Same {
  using type = T;
};

}  // namespace detail

// The value as the user gave it, short: a string quoted, a long one cut ("'abc'", "2.5", "[1, 2]").
inline std::string paramExcerpt(const ParamValue& v) {
  const std::string text = detail::fullText(v);
  return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

// The one wording of a wrong type: "parameter ~KEY is a string ('abc') but must be an integer (DOC)".
[[noreturn]] inline void throwWrongType(const std::string& key, const ParamValue& v, const std::string& wanted,
                                        const std::string& doc) {
  throw std::invalid_argument("parameter ~" + key + " is " + paramTypeName(v) + " (" + paramExcerpt(v) +
                              ") but must be " + wanted + (doc.empty() ? "" : " (" + doc + ")"));
}

// The one wording of a value out of range: "parameter ~KEY must be in [LO, HI], got V (NOTE)".
// Returns the value when it is in range. A NaN is in no range.
template <class T>
T checkInRange(const std::string& key, T value, typename detail::Same<T>::type lo, typename detail::Same<T>::type hi,
               const std::string& note = "") {
  static_assert(std::is_arithmetic_v<T>, "a range is of numbers");
  if (!(value >= lo && value <= hi)) {
    detail::outOfRange(key, "in [" + paramNumberText(lo) + ", " + paramNumberText(hi) + "]", paramNumberText(value),
                       note);
  }
  return value;
}

namespace detail {

// A one-sided bound, `within` being the comparison's result; a real must also be finite.
template <class T>
T checkBound(const std::string& key, T value, bool within, const char* op, T lo, const std::string& note) {
  static_assert(std::is_arithmetic_v<T>, "a bound is a number");
  std::string requirement = std::string(op) + " " + paramNumberText(lo);
  if constexpr (std::is_floating_point_v<T>) {
    within = within && std::isfinite(value);
    requirement = "a finite number " + requirement;
  }
  if (!within) outOfRange(key, requirement, paramNumberText(value), note);
  return value;
}

}  // namespace detail

// The same for a lower bound only: "parameter ~KEY must be >= LO, got V". A real must also be
// finite ("must be a finite number >= LO"): an infinite timeout or rate is no setting.
template <class T>
T checkAtLeast(const std::string& key, T value, typename detail::Same<T>::type lo, const std::string& note = "") {
  return detail::checkBound<T>(key, value, value >= lo, ">=", lo, note);
}

// The same for a strict lower bound: "parameter ~KEY must be > LO, got V" (a real: finite too).
template <class T>
T checkAbove(const std::string& key, T value, typename detail::Same<T>::type lo, const std::string& note = "") {
  return detail::checkBound<T>(key, value, value > lo, ">", lo, note);
}

// Where the parameters come from: a node's private namespace.
class ParamSource {
 public:
  virtual ~ParamSource() = default;
  // The value of the private parameter `key` ("num_envs"), or nullopt when it is not set.
  virtual std::optional<ParamValue> get(const std::string& key) const = 0;
  // Every private parameter that is set, relative to the node's namespace ("num_envs", "a/b").
  virtual std::vector<std::string> keys() const = 0;
};

class ParamReader {
 public:
  // node: the node's name in the unknown-key message ("env_server"); see: where its parameters
  // are documented, for the same message ("" for none).
  ParamReader(std::unique_ptr<ParamSource> source, std::string node, std::string see = "")
      : source_(std::move(source)), node_(std::move(node)), see_(std::move(see)) {}

  // The typed getters: nullopt when the parameter is not set (the caller keeps its default), the
  // value when it has the type, else std::invalid_argument in the wrong-type wording with `doc`
  // (what the parameter means and takes). Each records the key as one this node reads.

  // An integer: an int, a real with an integral value (YAML reads 1e6 as a real) or a decimal
  // string (XmlRpc integers are 32-bit: a larger seed arrives as <param type="str">).
  std::optional<int64_t> integer(const std::string& key, const std::string& doc) {
    const std::optional<ParamValue> v = fetch(key);
    if (!v) return std::nullopt;
    return toInteger(key, *v, doc);
  }
  // The same, in [lo, hi].
  std::optional<int64_t> integer(const std::string& key, const std::string& doc, int64_t lo, int64_t hi,
                                 const std::string& note = "") {
    const std::optional<int64_t> n = integer(key, doc);
    if (n) checkInRange(key, *n, lo, hi, note);
    return n;
  }
  // A real: an int, a real, or a string that is a number and nothing else ("inf", "-inf", and
  // "1e-05", which YAML 1.1 reads as a string).
  std::optional<double> real(const std::string& key, const std::string& doc) {
    const std::optional<ParamValue> v = fetch(key);
    if (!v) return std::nullopt;
    if (v->type == ParamValue::Type::kDouble) return v->real;
    if (v->type == ParamValue::Type::kInt) return static_cast<double>(v->integer);
    if (v->type == ParamValue::Type::kString && !v->text.empty()) {
      char* end = nullptr;
      const double d = std::strtod(v->text.c_str(), &end);
      if (*end == '\0') return d;
    }
    throwWrongType(key, *v, "a number", doc);
  }
  // A boolean, and nothing else ("true" in quotes is a string: a typo of the user's type).
  std::optional<bool> flag(const std::string& key, const std::string& doc) {
    const std::optional<ParamValue> v = fetch(key);
    if (!v) return std::nullopt;
    if (v->type != ParamValue::Type::kBoolean) throwWrongType(key, *v, "true or false", doc);
    return v->boolean;
  }
  // A string, and nothing else.
  std::optional<std::string> text(const std::string& key, const std::string& doc) {
    const std::optional<ParamValue> v = fetch(key);
    if (!v) return std::nullopt;
    if (v->type != ParamValue::Type::kString) throwWrongType(key, *v, "a string", doc);
    return v->text;
  }
  // A list of integers (each element as integer() takes it; a bad one is named ~KEY[i]).
  std::optional<std::vector<int64_t>> intList(const std::string& key, const std::string& doc) {
    const std::optional<ParamValue> v = fetch(key);
    if (!v) return std::nullopt;
    if (v->type != ParamValue::Type::kList) throwWrongType(key, *v, "a list of integers", doc);
    std::vector<int64_t> out;
    for (size_t i = 0; i < v->items.size(); ++i) {
      out.push_back(toInteger(key + "[" + std::to_string(i) + "]", v->items[i], doc));
    }
    return out;
  }

  // Keys this node reads in some other way than through this reader.
  void alsoReads(const std::vector<std::string>& keys) {
    for (const std::string& k : keys) record(k);
  }
  // The keys read so far (and alsoReads'), in the order first read.
  const std::vector<std::string>& readKeys() const { return read_; }

  // Every private parameter must be one this node reads: a typo (_num_env:=4) would otherwise be
  // ignored and the node would run with the default. Call it after every read; throws for the
  // first other one: "unknown parameter ~KEY (did you mean ~K?): NODE reads ~a, ~b (see SEE)".
  void rejectUnknown() const {
    for (const std::string& key : source_->keys()) {
      const std::string top = key.substr(0, key.find('/'));  // ~a/b is part of ~a
      if (std::find(read_.begin(), read_.end(), top) != read_.end()) continue;
      std::string list, closest;
      size_t best = 3;  // a typo is at most two edits away
      for (const std::string& k : read_) {
        list += (list.empty() ? "~" : ", ~") + k;
        const size_t d = detail::editDistance(top, k);
        if (d < best) {
          best = d;
          closest = k;
        }
      }
      throw std::invalid_argument(
          "unknown parameter ~" + key + (closest.empty() ? "" : " (did you mean ~" + closest + "?)") + ": " + node_ +
          " reads " + (list.empty() ? "no parameters" : list) + (see_.empty() ? "" : " (see " + see_ + ")"));
    }
  }

 private:
  void record(const std::string& key) {
    if (std::find(read_.begin(), read_.end(), key) == read_.end()) read_.push_back(key);
  }
  std::optional<ParamValue> fetch(const std::string& key) {
    record(key);
    return source_->get(key);
  }
  static int64_t toInteger(const std::string& key, const ParamValue& v, const std::string& doc) {
    if (v.type == ParamValue::Type::kInt) return v.integer;
    // below 2^53 every integer is exact in a double; 2.5 is not an integer
    if (v.type == ParamValue::Type::kDouble && std::floor(v.real) == v.real && std::abs(v.real) < 9e15) {
      return static_cast<int64_t>(v.real);
    }
    if (v.type == ParamValue::Type::kString) {
      try {
        size_t used = 0;
        const long long n = std::stoll(v.text, &used);
        if (used == v.text.size()) return n;
      } catch (const std::exception&) {
        // not a number, or beyond 64 bits: the wrong-type message below
      }
    }
    throwWrongType(key, v, "an integer", doc);
  }

  std::unique_ptr<ParamSource> source_;
  std::string node_, see_;
  std::vector<std::string> read_;
};

}  // namespace cemsac::common
