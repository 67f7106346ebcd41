#pragma once
// Reading JSON input with errors a user can act on: every failure is an
// InputError "<source>: <json path>: <problem>", e.g.
// "scenes/x.json: shapes[2]: unknown key 'radious' (did you mean 'radius'?)".
// Used by the scene file; kept apart so other input files can share it.

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

// Parses JSON text. Syntax errors, truncation, duplicate keys and numbers that
// overflow to infinity (JSON has no NaN or Inf literal, but 1e999 is valid
// syntax) are InputErrors giving the line, column and JSON path where known.
nlohmann::json parseJsonText(const std::string& text, const std::string& sourceName);

// Levenshtein distance (insertions, deletions, substitutions each cost 1).
std::size_t editDistance(std::string_view a, std::string_view b);

// " (did you mean 'radius'?)" when a valid word is close to `word`, otherwise
// " (valid: a, b, c)".
std::string suggestWord(std::string_view word, std::initializer_list<std::string_view> valid);

// A JSON value together with where it is, so that every check can say where.
class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string path, std::string sourceName);

  const nlohmann::json& json() const { return *value_; }
  const std::string& path() const { return path_; }

  // Throws "<source>: <path>: <problem>".
  [[noreturn]] void fail(const std::string& problem) const;

  // Object access; `at` fails when the key is missing.
  bool has(const std::string& key) const;
  JsonField at(const std::string& key) const;
  std::optional<JsonField> find(const std::string& key) const;
  // Fails on the first key not in `allowed`, suggesting the nearest.
  void requireObject(std::initializer_list<std::string_view> allowed) const;

  // Typed values; each fails on a wrong type and on non-finite numbers.
  std::vector<JsonField> array() const;
  std::vector<JsonField> array(std::size_t size) const;  // exactly `size` elements
  double number() const;
  double positive() const;  // > 0
  long long integer() const;
  bool boolean() const;
  std::string string() const;
  Vec3 vec3() const;
  // A 3x4 row-major matrix: three rows of four numbers, or twelve numbers.
  Eigen::Matrix<double, 3, 4> matrix3x4() const;

 private:
  std::string typeName() const;

  const nlohmann::json* value_;
  std::string path_;
  std::string sourceName_;
};

}  // namespace radfmm
