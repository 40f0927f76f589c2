// TempDir: a fresh directory under $TMPDIR (or /tmp), removed with its
// contents when the object dies. For tests only.
#ifndef KICKOFF_TESTS_SUPPORT_TEMP_DIR_H_
#define KICKOFF_TESTS_SUPPORT_TEMP_DIR_H_

#include <string>

namespace kickoff::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // path() + "/" + name
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Writes content to File(name) and returns that path.
  std::string Write(const std::string& name, const std::string& content) const;

 private:
  std::string path_;
};

// The text of a file (empty when it cannot be read).
std::string ReadFile(const std::string& path);

// A file of the source tree, e.g. SourcePath("configs/teams/minisim.json").
std::string SourcePath(const std::string& relative);

// A file of the real rcssserver logs: $KICKOFF_SHARED_DATA/name, else
// ../shared/data/name next to the checkout (tests skip when it is absent).
std::string SharedData(const std::string& name);

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_TEMP_DIR_H_
