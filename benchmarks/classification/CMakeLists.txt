# One freqselect prediction (features + SVM) with the shipped model; features and SVM apart.
masa_benchmark(classification_bench SOURCES classification_bench.cpp DEPS masa::classification masa::urban_sounds)
