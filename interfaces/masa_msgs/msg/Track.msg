# One soundloc track with a persistent id.
uint32 id
float32 azimuth
float32 confidence
float32 age
