# freqselect's urban-sound class of the last ~2 s of the reference mic (/masa/sound_class).
# decision_values: one per class of the model (its class list order); > 0 favours the class.
string class_name
float32[] decision_values
std_msgs/Header header
