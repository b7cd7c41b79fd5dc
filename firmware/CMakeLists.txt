# Runtime library (allocation-free C++17) and, when cross-compiling, the target images.
