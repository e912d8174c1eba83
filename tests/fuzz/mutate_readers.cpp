// The readers' fuzz harness (bench/fuzz/fuzz_readers.cpp) run without libFuzzer, so that CI
// keeps it running with g++ under the sanitizers: each seed of tests/fuzz_corpus once, then
// seeded mutations of them (bytes flipped, inserted, deleted, runs repeated, numbers replaced by
// extreme ones, seeds spliced) until the time or the count runs out. A reader that lets anything
// but its own error through aborts in the harness, and a sanitizer report fails the run.
//   mutate_readers CORPUS_DIR SECONDS SEED
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void run(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

// Numbers at the edges of what the readers take: overflow, underflow, signs, non-numbers.
const char* const extreme_numbers[] = {"1e308", "1e309", "-1e308", "4.9e-324", "-0",  "0",
                                       "nan",   "inf",   "-1",     "1e-300",   "2.5", "18446744073709551617",
                                       "9e15",  "1e6",   ""};

std::string mutated(std::string text, const std::vector<std::string>& seeds, std::mt19937_64& random) {
  auto pick = [&](std::size_t n) {
    return n == 0 ? std::size_t{0} : std::uniform_int_distribution<std::size_t>(0, n - 1)(random);
  };
  const std::size_t edits = 1 + pick(8);
  for (std::size_t e = 0; e < edits; ++e) {
    const std::size_t at = pick(text.size() + 1);
    switch (pick(6)) {
      case 0:  // a byte flipped
        if (!text.empty()) text[std::min(at, text.size() - 1)] ^= static_cast<char>(1u << pick(8));
        break;
      case 1:  // a byte inserted
        text.insert(at, 1, static_cast<char>(pick(256)));
        break;
      case 2:  // a run deleted
        text.erase(at, pick(64));
        break;
      case 3: {  // a run repeated (lines, rows, whole snapshots)
        const std::string run_of = text.substr(at, pick(256));
        text.insert(at, run_of);
        break;
      }
      case 4: {  // a number replaced by an extreme one
        const auto digit = text.find_first_of("0123456789", at);
        if (digit == std::string::npos) break;
        const auto end = text.find_first_not_of("0123456789.eE+-", digit);
        text.replace(digit, (end == std::string::npos ? text.size() : end) - digit,
                     extreme_numbers[pick(std::size(extreme_numbers))]);
        break;
      }
      default: {  // spliced with another seed, the reader kept
        const std::string& other = seeds[pick(seeds.size())];
        if (!other.empty()) text = text.substr(0, at) + other.substr(pick(other.size()));
      }
    }
  }
  if (text.size() > 65536) text.resize(65536);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: mutate_readers CORPUS_DIR SECONDS SEED\n");
    return 2;
  }
  std::vector<std::string> seeds;
  for (const auto& entry : std::filesystem::directory_iterator(argv[1])) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    seeds.push_back(bytes.str());
  }
  if (seeds.empty()) {
    std::fprintf(stderr, "mutate_readers: no seeds in %s\n", argv[1]);
    return 2;
  }
  for (const auto& seed : seeds) run(seed);
  const double seconds = std::stod(argv[2]);
  std::mt19937_64 random(std::stoull(argv[3]));
  const auto start = std::chrono::steady_clock::now();
  std::size_t inputs = 0;
  constexpr std::size_t most_inputs = 200000;
  while (inputs < most_inputs &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds) {
    const std::string& seed = seeds[inputs % seeds.size()];
    run(mutated(seed, seeds, random));
    ++inputs;
  }
  std::printf("mutate_readers: %zu seeds and %zu mutated inputs, every refusal the reader's own\n", seeds.size(),
              inputs);
  return 0;
}
