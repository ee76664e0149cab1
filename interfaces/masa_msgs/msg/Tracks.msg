masa_msgs/Track[] tracks
std_msgs/Header header
