masa_test(test_subprocess SOURCES test_subprocess.cpp DEPS masa::subprocess LABELS unit)
