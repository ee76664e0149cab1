# doaoptimizer_brute asks onlinesqa_brute for the estimated quality of several steerings of the same
# window (/masa/brute_request; the reference's BruteTheta service request). Candidates: `steps`
# directions evenly spaced over theta ± range (steps = 1: theta alone). id: the request's number,
# carried by the answer. header.stamp: sample clock when asked.
float32 theta
float32 range
int32 steps
uint32 id
std_msgs/Header header
