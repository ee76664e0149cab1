# RMS and peak per channel over the last interval, dBFS.
float32[] rms_db
float32[] peak_db
std_msgs/Header header
