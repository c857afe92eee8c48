#include "span_code.h"

#include <cstdlib>
#include <stdexcept>

namespace mocap {
namespace spancode {

namespace {

void putCount(std::vector<std::uint8_t>& out, unsigned v) {
  if (v < 255) {
    out.push_back(static_cast<std::uint8_t>(v));
  } else {
    out.push_back(255);
    out.push_back(static_cast<std::uint8_t>(v & 0xffu));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
  }
}

void putDelta(std::vector<std::uint8_t>& out, int d) {
  if (d > -128 && d < 128) {
    out.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(d)));
  } else {
    out.push_back(0x80);
    const auto v = static_cast<std::uint16_t>(static_cast<std::int16_t>(d));
    out.push_back(static_cast<std::uint8_t>(v & 0xffu));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
  }
}

}  // namespace

std::size_t encode(const std::vector<std::vector<std::uint16_t>>& rows, std::vector<std::uint8_t>& out) {
  if (rows.empty()) return 0;
  std::vector<std::uint8_t> main, side;  // main: one nibble an element
  const std::vector<std::uint16_t> none;
  const std::vector<std::uint16_t>* above = &none;
  for (const std::vector<std::uint16_t>& ends : rows) {
    if (ends.size() % 2 != 0 || ends.size() > static_cast<std::size_t>(kMaxWidth))
      throw std::invalid_argument("spancode::encode: a row's run ends must come in pairs");
    bool continues = !ends.empty() && ends.size() == above->size();
    for (std::size_t i = 0; continues && i < ends.size(); ++i) {
      const int d = static_cast<int>(ends[i]) - (*above)[i];
      continues = d >= kWideMin && d <= kWideMax;
    }
    if (continues) {
      for (std::size_t i = 0; i < ends.size(); i += 2) {
        const int d0 = static_cast<int>(ends[i]) - (*above)[i];
        const int d1 = static_cast<int>(ends[i + 1]) - (*above)[i + 1];
        if (std::abs(d0) <= 1 && std::abs(d1) <= 1) {
          main.push_back(static_cast<std::uint8_t>((d0 + 1) * 3 + (d1 + 1)));
        } else {
          main.push_back(kWidePair);
          side.push_back(static_cast<std::uint8_t>((d0 - kWideMin) | ((d1 - kWideMin) << 4)));
        }
      }
    } else {
      main.push_back(kNewRow);
      putCount(side, static_cast<unsigned>(ends.size() / 2));
      for (std::size_t i = 0; i < ends.size(); ++i) {
        const int base = i < above->size() ? (*above)[i] : (i > 0 ? ends[i - 1] : 0);
        putDelta(side, static_cast<int>(ends[i]) - base);
      }
    }
    above = &ends;
  }
  if (main.size() > 0xffffu) throw std::invalid_argument("spancode::encode: silhouette too large");
  const std::size_t start = out.size();
  out.push_back(static_cast<std::uint8_t>(main.size() & 0xffu));
  out.push_back(static_cast<std::uint8_t>(main.size() >> 8));
  for (std::size_t i = 0; i < main.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(main[i] | (i + 1 < main.size() ? main[i + 1] << 4 : 0)));
  out.insert(out.end(), side.begin(), side.end());
  return out.size() - start;
}

}  // namespace spancode
}  // namespace mocap
