#!/usr/bin/env bash
# Agents cannot tell how they are hosted: no agent source under ROOT/agents starts or syncs
# threads itself (<thread>, <mutex>, <condition_variable>, std::thread) or reaches into the live
# host (masa/live/, libjack). Work taken off the audio path goes through rt::DeferredWork, which
# the host provides. Fails, listing the lines, otherwise.
#   scripts/check_agent_hosting.sh ROOT
set -euo pipefail
root="${1:?usage: check_agent_hosting.sh ROOT}"
cd "$root"
hits=$(find agents -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cmake' \) 2>/dev/null | sort |
       xargs -r grep -HnE '#include <(thread|mutex|condition_variable|shared_mutex)>|std::(thread|mutex|condition_variable)|masa/live/|masa::live|jack/jack\.h|PkgConfig::JACK' || true)
if [ -n "$hits" ]; then
  echo "agents that know how they are hosted (use rt::DeferredWork; keep live-host code in runtime/live):"
  echo "$hits"
  exit 1
fi
echo "agents: none starts threads or reaches into the live host"
