# Benchmarks are added per module (Google Benchmark); `make bench` runs them all.
