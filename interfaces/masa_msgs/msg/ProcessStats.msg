# What a live MASA process (masa live, masa agent) reports about itself on /masa/stats once a second.
# process: its JACK client name. periods, xruns: JACK periods seen and xruns reported to it since the
# start. header.stamp: the process's sample clock.
string process
uint64 periods
uint64 xruns
masa_msgs/AgentTiming[] agents
std_msgs/Header header
