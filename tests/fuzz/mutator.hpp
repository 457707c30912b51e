// A small deterministic mutation fuzzer for the parser fuzz tests (STYLE.md: each parser has a
// fuzz target). libFuzzer needs clang, which cannot build this code base on Debian 12 (its
// libstdc++ 12 std::expected), so the fuzz targets run as doctest cases under the suite's
// sanitizers: every input is a seed file mutated a few times by the classic operators of
// AFL/libFuzzer (bit flips, byte sets, interesting values, deletions, insertions, chunk
// copies, truncation, token swaps for numbers), from a fixed seed, so a failure reproduces.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <string_view>

namespace contessa::test {

class Mutator {
 public:
  explicit Mutator(std::uint32_t seed) : rng_(seed) {}

  /// `input` changed by 1..maxSteps mutations.
  std::string mutate(std::string_view input, int maxSteps = 4) {
    std::string s(input);
    const int steps = 1 + static_cast<int>(below(static_cast<std::uint32_t>(maxSteps)));
    for (int i = 0; i < steps; ++i) step(s);
    return s;
  }

 private:
  std::uint32_t below(std::uint32_t n) {
    return n == 0 ? 0 : static_cast<std::uint32_t>(rng_() % n);
  }
  std::size_t at(const std::string& s) {
    return s.empty() ? 0 : below(static_cast<std::uint32_t>(s.size()));
  }

  void step(std::string& s) {
    static constexpr const char* kTokens[] = {"0",          "-1",         "1e308",
                                              "-1e308",     "nan",        "inf",
                                              "4294967295", "2147483648", "99999999999999999999",
                                              "",           " ",          "\n",
                                              "=",          "[",          "]",
                                              "{",          "}",          ",",
                                              "\"",         "-0",         "1e-320"};
    switch (below(9)) {
      case 0:  // flip a bit
        if (!s.empty()) {
          const std::size_t p = at(s);
          s[p] = static_cast<char>(s[p] ^ (1 << below(8)));
        }
        break;
      case 1:  // set a byte to an interesting value
        if (!s.empty()) {
          static constexpr unsigned char kBytes[] = {0,    1,   0x7f, 0x80, 0xff,
                                                     '\n', ' ', '-',  '9',  '.'};
          const std::size_t p = at(s);
          s[p] = static_cast<char>(kBytes[below(sizeof kBytes)]);
        }
        break;
      case 2: {  // delete a run
        const std::size_t p = at(s);
        const std::size_t n = 1 + below(16);
        s.erase(p, n);
        break;
      }
      case 3: {  // insert random bytes
        const std::size_t p = at(s);
        const std::size_t n = 1 + below(8);
        std::string ins(n, '\0');
        for (char& c : ins) c = static_cast<char>(below(256));
        s.insert(p, ins);
        break;
      }
      case 4: {  // copy a chunk elsewhere
        if (s.size() < 2) break;
        const std::size_t from = at(s);
        const std::size_t len = 1 + below(64);
        const std::size_t to = at(s);
        s.insert(to, s.substr(from, len));
        break;
      }
      case 5:  // truncate
        s.resize(at(s));
        break;
      case 6: {  // replace a number (a run of digits) by a hostile token
        const std::size_t p = at(s);
        const std::size_t b = s.find_first_of("0123456789", p);
        if (b == std::string::npos) break;
        const std::size_t e = s.find_first_not_of("0123456789.eE+-", b);
        const char* token = kTokens[below(std::size(kTokens))];
        s.replace(b, (e == std::string::npos ? s.size() : e) - b, token);
        break;
      }
      case 7: {  // duplicate a line
        const std::size_t p = at(s);
        const std::size_t b = s.rfind('\n', p), e = s.find('\n', p);
        const std::size_t lb = b == std::string::npos ? 0 : b + 1;
        const std::size_t le = e == std::string::npos ? s.size() : e + 1;
        s.insert(le, s.substr(lb, le - lb));
        break;
      }
      default: {  // swap two bytes
        if (s.size() < 2) break;
        const std::size_t a = at(s);  // one at a time: argument order is unspecified
        const std::size_t b = at(s);
        std::swap(s[a], s[b]);
        break;
      }
    }
  }

  std::mt19937 rng_;
};

}  // namespace contessa::test
