# One agent's share of a live process's statistics (see ProcessStats). Counts are totals since the start.
string name
uint64 process_calls          # blocks processed
float32 process_ms_mean       # mean wall time of one process() call, ms
float32 process_ms_max        # longest process() call, ms
uint64 dropped_periods        # input periods lost because the agent fell behind
uint64 messages_dropped       # messages lost to a full inbox
uint64 output_underruns       # JACK output periods with no audio ready
