// Fast, exact number text: shortest round-trip formatting and strict parsing.
#pragma once
#include <cctype>
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

namespace facerig {

/// Appends the shortest text that reads back as exactly `value`.
inline void append_number(std::string& out, double value) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? end : buf);
}
inline void append_number(std::string& out, long long value) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? end : buf);
}
inline void append_number(std::string& out, int value) { append_number(out, (long long)value); }

/// Parses all of `text` as a number; false on any trailing or missing characters.
template <class T>
bool parse_number(std::string_view text, T& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

/// `text` without leading and trailing white space.
inline std::string_view trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  return text;
}

/// The items of `text` between `separator`s, as they are; empty ones kept (positions matter, as
/// in a CSV row): "a,,b" gives "a", "", "b"; "" gives one empty item.
inline std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> items;
  for (std::size_t at = 0;;) {
    const std::size_t end = text.find(separator, at);
    items.push_back(text.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at));
    if (end == std::string_view::npos) return items;
    at = end + 1;
  }
}

/// The items of `text` between `separator`s, trimmed; empty items are dropped.
inline std::vector<std::string_view> split_trimmed(std::string_view text, char separator) {
  std::vector<std::string_view> items;
  for (const std::string_view item : split(text, separator))
    if (const auto t = trim(item); !t.empty()) items.push_back(t);
  return items;
}

}  // namespace facerig
