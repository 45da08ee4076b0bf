// Replays the fuzz corpus (fuzz/corpus/READER/*: the seeds and every input a fuzzer caught)
// through the fuzz entry functions: bad input may be refused with facerig::Error, nothing
// may crash, throw anything else, or return a result that breaks the reader's promises.
#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <ostream>
#include <vector>

#include "../../fuzz/fuzz_entry.h"
#include "core/files.h"

namespace fs = std::filesystem;

namespace facerig::fuzz {
// Test names and ctest show the reader's name, not the struct's bytes.
void PrintTo(const Reader& reader, std::ostream* os) { *os << reader.name; }
}  // namespace facerig::fuzz

namespace {

std::vector<fs::path> corpus_files(std::string_view reader) {
  const fs::path dir = fs::path(FACERIG_SOURCE_DIR) / "fuzz" / "corpus" / reader;
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

class FuzzCorpus : public testing::TestWithParam<facerig::fuzz::Reader> {};

TEST_P(FuzzCorpus, EveryInputIsReadOrRefusedWithAnError) {
  const auto& reader = GetParam();
  const auto files = corpus_files(reader.name);
  ASSERT_FALSE(files.empty()) << "fuzz/corpus/" << reader.name << " is empty or missing";
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::string bytes = facerig::read_file(file);
    try {
      reader.entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "escaped: " << e.what();
    } catch (...) {
      ADD_FAILURE() << "escaped: an exception that is not a std::exception";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus, testing::ValuesIn(facerig::fuzz::readers()),
                         [](const auto& reader) { return std::string(reader.param.name); });

}  // namespace
