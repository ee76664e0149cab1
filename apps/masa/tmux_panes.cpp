#include "tmux_panes.hpp"

#include "masa/runtime/agent.hpp"
#include "masa/subprocess/subprocess.hpp"

namespace masa::cli {

namespace fs = std::filesystem;

namespace {
std::string quoted(const std::string& s) {  // for the pane's shell command
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

int TmuxPanes::tmux(const std::vector<std::string>& args) const {
  std::vector<std::string> all{"tmux"};
  if (!socket_.empty()) all.insert(all.end(), {"-L", socket_});
  all.insert(all.end(), args.begin(), args.end());
  // Not captured: tmux (and the server it starts) writes where we write. The coordinator
  // blocks SIGINT/SIGTERM/SIGCHLD for its signalfd; subprocess::run clears that mask.
  const auto r = subprocess::run(all, {.working_dir = {}, .merge_stderr = false, .capture = false});
  return r.started ? r.exit_code : -1;
}

TmuxPanes::TmuxPanes(std::string session, std::string socket, fs::path log_dir, const std::vector<std::string>& agents)
    : session_(std::move(session)), socket_(std::move(socket)), log_dir_(std::move(log_dir)) {
  if (tmux({"-V"}) != 0) throw rt::ConfigError("--tmux needs tmux (Debian: apt install tmux)");
  if (tmux({"has-session", "-t", "=" + session_}) == 0)
    throw rt::ConfigError("--tmux: a tmux session '" + session_ + "' exists already (tmux kill-session -t " + session_ + ")");
  fs::create_directories(log_dir_);
  for (const auto& a : agents) {
    logs_[a].open(log_dir_ / (a + ".log"), std::ios::app);
    if (!logs_[a]) throw rt::ConfigError("--tmux: cannot write " + (log_dir_ / (a + ".log")).string());
  }
  for (size_t k = 0; k < agents.size(); ++k) {
    const std::string follow = "tail -n +1 -F " + quoted((log_dir_ / (agents[k] + ".log")).string());
    const int rc = k == 0 ? tmux({"new-session", "-d", "-s", session_, "-x", "200", "-y", "50", follow})
                          : tmux({"split-window", "-t", session_, follow});
    if (rc != 0) {
      if (k > 0) tmux({"kill-session", "-t", "=" + session_});
      throw rt::ConfigError("--tmux: tmux could not make the pane of " + agents[k]);
    }
    tmux({"select-pane", "-t", session_, "-T", agents[k]});
    tmux({"select-layout", "-t", session_, "tiled"});  // room for the next split
  }
  tmux({"set-option", "-t", session_, "pane-border-status", "top"});
}

TmuxPanes::~TmuxPanes() { tmux({"kill-session", "-t", "=" + session_}); }

void TmuxPanes::append(const std::string& agent, const std::string& line) {
  auto it = logs_.find(agent);
  if (it == logs_.end()) return;
  it->second << line << '\n';
  it->second.flush();
}

std::string TmuxPanes::attach_command() const {
  return "tmux " + (socket_.empty() ? std::string() : "-L " + socket_ + " ") + "attach -t " + session_;
}

}  // namespace masa::cli
