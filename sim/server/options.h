// Options: minisim's command line and configuration files, in rcssserver's
// syntax (rcssserver-reference.md §1.1-1.2).
//
// Arguments are joined with spaces and parsed as `[-[-]]namespace::name=value`
// assignments, `include=FILE` and `[namespace::]help`, the grammar of a config
// file (comments with #, // and /* */; values bare or quoted). Namespaces
// server::, player::, CSVSaver:: and minisim:: are known: an unknown name in
// one of them is an error; an unknown namespace is ignored, as rcssserver
// does. With RCSS_CONF_DIR set, server.conf, player.conf and CSVSaver.conf are
// read from there first (and created with a version line when missing); the
// user's home is never read.
#ifndef KICKOFF_SIM_SERVER_OPTIONS_H_
#define KICKOFF_SIM_SERVER_OPTIONS_H_

#include <map>
#include <string>
#include <vector>

namespace kickoff::sim {

inline constexpr const char* kMinisimVersion = "19.0.0-minisim1";

class Options {
 public:
  Options();  // every known option at its default

  // Parses argv[1..]; returns "" or the error to print (the caller exits 1).
  // Sets help_requested() for `help`.
  std::string ParseCommandLine(const std::vector<std::string>& args);
  // Reads the three config files of dir (creating them when absent).
  std::string ReadConfigDir(const std::string& dir);

  bool help_requested() const { return help_; }
  std::string HelpText() const;

  bool Bool(const std::string& name) const;
  long Int(const std::string& name) const;
  double Double(const std::string& name) const;
  std::string String(const std::string& name) const;
  bool WasSet(const std::string& name) const;

  // (name, value) pairs of a namespace, sorted, for the log's server_param.
  std::vector<std::pair<std::string, std::string>> Namespace(const std::string& ns) const;

 private:
  enum class Type { kBool, kInt, kDouble, kString };
  struct Option {
    Type type;
    std::string value;  // normalised text: bools as 0/1, strings unquoted
    bool set = false;
  };

  std::string Parse(const std::string& text, const std::string& base_dir, int depth);
  std::string Assign(const std::string& name, const std::string& value, bool quoted);
  void Define(const std::string& name, Type type, const std::string& value);

  std::map<std::string, Option> options_;
  bool help_ = false;
};

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_SERVER_OPTIONS_H_
