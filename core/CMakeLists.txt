ballistic_add_module(core SOURCES
  src/atomic_file.cpp
  src/file_read.cpp
  src/hash.cpp
  src/normal.cpp
  src/numbers.cpp
  src/paper.cpp
  src/psychometric.cpp
  src/random.cpp
  src/trial.cpp
)
