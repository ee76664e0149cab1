float32[] data
uint16 size
std_msgs/Header header
