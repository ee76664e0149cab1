# onlinesqa's non-intrusive quality estimate of one capture window of the enhanced speech (/masa/quality).
# Raw values are this window's estimate; *_smoothed are the exponentially smoothed values that /STOI and
# /SDR carry. speech_share: share of the window's 10 ms VAD frames that were speech. response_time: seconds
# from the window's completion at the agent to this message. header.stamp: sample clock of the window's end.
float32 stoi
float32 stoi_smoothed
float32 si_sdr
float32 si_sdr_smoothed
float32 speech_share
float32 window_seconds
float32 response_time
std_msgs/Header header
