# The room simulator: the paper preset end to end (the issue's budget: under 60 s on one core),
# and its parts (responses, convolution, diffuse noise).
masa_benchmark(bench_sim SOURCES bench_sim.cpp DEPS masa::scenes masa::sim)
