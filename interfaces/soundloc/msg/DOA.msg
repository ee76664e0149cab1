float32[] doas
float32[] confs
uint16 size
std_msgs/Header header
