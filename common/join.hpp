// Words joined for messages: "b, s".
#pragma once
#include <string>
#include <vector>

namespace granmix {

inline std::string join(const std::vector<std::string>& words, const std::string& separator = ", ") {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : separator) + w;
  return out;
}

}  // namespace granmix
