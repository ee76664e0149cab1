float32[] w
uint16 size
std_msgs/Header header
