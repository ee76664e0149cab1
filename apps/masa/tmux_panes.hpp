#pragma once
// `masa coord --tmux`: one tmux pane per agent. The coordinator keeps supervising the agents
// (their output still comes through its pipes); each agent's lines go to its own log file, and
// every pane follows one file, so a restarted agent stays in its pane.
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace masa::cli {

class TmuxPanes {
 public:
  // Creates the detached session `session` (on the tmux server `socket` when not empty: tmux -L)
  // with one pane per agent, titled with its name. Throws rt::ConfigError when tmux is missing,
  // the session exists already, or tmux fails.
  TmuxPanes(std::string session, std::string socket, std::filesystem::path log_dir, const std::vector<std::string>& agents);
  ~TmuxPanes();  // kills the session (the log files stay)
  TmuxPanes(const TmuxPanes&) = delete;
  TmuxPanes& operator=(const TmuxPanes&) = delete;

  void append(const std::string& agent, const std::string& line);
  std::string attach_command() const;
  const std::filesystem::path& log_dir() const { return log_dir_; }

 private:
  int tmux(const std::vector<std::string>& args) const;

  std::string session_, socket_;
  std::filesystem::path log_dir_;
  std::map<std::string, std::ofstream> logs_;
};

}  // namespace masa::cli
