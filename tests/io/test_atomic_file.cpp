// writeFileAtomically (lib/atshift/io/atomic_file.hpp): a result file is complete or absent. A
// write that throws or fails leaves no file under the name and no partial file beside it, and a
// file that was there keeps its old content whole; a file that cannot be created or moved into
// place is an error naming the path.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/io/atomic_file.hpp"
#include "support/temporary_directory.hpp"
#include "support/thrown_message.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  std::vector<std::string> filesInDirectory() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_.path())) names.push_back(entry.path().filename().string());
    return names;
  }
  static std::string contentOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  std::string messageOfWrite(const std::function<void(std::ostream&)>& write) const {
    return testing::messageOf<std::runtime_error>([&] { writeFileAtomically(path_, write); });
  }

  const testing::TemporaryDirectory directory_{"atomic-file"};
  const std::string path_ = directory_.file("summary.json");
};

TEST_F(AtomicFile, AWrittenFileHasTheWholeContentAndNothingBesideIt) {
  const std::string content(100000, 'x');  // larger than a stream buffer
  writeFileAtomically(path_, content + "\nend\n");
  EXPECT_EQ(contentOf(path_), content + "\nend\n");
  EXPECT_EQ(filesInDirectory(), std::vector<std::string>{"summary.json"});
  writeFileAtomically(path_, [](std::ostream& out) { out << "{}\n"; });  // replaces it
  EXPECT_EQ(contentOf(path_), "{}\n");
}

TEST_F(AtomicFile, AWriteThatThrowsLeavesNothingAndAnOldFileWhole) {
  const auto throwing = [](std::ostream& out) {
    out << "{\"half\": ";
    throw std::runtime_error("interrupted");
  };
  EXPECT_THROW(writeFileAtomically(path_, throwing), std::runtime_error);
  EXPECT_TRUE(filesInDirectory().empty()) << "no file, and no partial one";

  writeFileAtomically(path_, "old and complete\n");
  EXPECT_THROW(writeFileAtomically(path_, throwing), std::runtime_error);
  EXPECT_EQ(contentOf(path_), "old and complete\n");
  EXPECT_EQ(filesInDirectory(), std::vector<std::string>{"summary.json"});
}

TEST_F(AtomicFile, AStreamThatFailsIsAnErrorAndLeavesNothing) {
  // As a full disk would: the stream goes bad while the content is written.
  const std::string message = messageOfWrite([](std::ostream& out) {
    out << "{";
    out.setstate(std::ios::badbit);
  });
  EXPECT_NE(message.find("writing '" + path_ + "' failed"), std::string::npos) << message;
  EXPECT_TRUE(filesInDirectory().empty());
}

TEST_F(AtomicFile, APathThatCannotBeWrittenOrReplacedIsNamed) {
  const std::string nowhere = directory_.file("no-such-dir/out.csv");
  EXPECT_NE(testing::messageOf<std::runtime_error>([&] { writeFileAtomically(nowhere, "x"); })
                .find("cannot write '" + nowhere + "'"),
            std::string::npos);
  // A directory under the name: the finished temporary cannot be renamed onto it, and goes.
  fs::create_directory(path_);
  const std::string message = messageOfWrite([](std::ostream& out) { out << "{}"; });
  EXPECT_NE(message.find("to '" + path_ + "'"), std::string::npos) << message;
  EXPECT_EQ(filesInDirectory(), std::vector<std::string>{"summary.json"});
  EXPECT_TRUE(fs::is_directory(path_));
}

}  // namespace
}  // namespace atshift
