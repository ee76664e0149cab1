# onlinesqa_brute's answer to a BruteRequest (/masa/brute_qualities; the reference's BruteTheta
# response): each candidate direction (degrees) with the estimated STOI and SI-SDR (dB) of the
# beam steered there over the last capture window. id: the request answered. header.stamp: sample
# clock of the window's end.
uint32 id
float32[] thetas
float32[] stoi
float32[] si_sdr
std_msgs/Header header
