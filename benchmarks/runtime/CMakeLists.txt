masa_benchmark(bench_executor SOURCES bench_executor.cpp DEPS masa::runtime masa_test_agents)
