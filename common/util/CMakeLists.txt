add_library(amsys_util
  src/cli.cpp
  src/config.cpp
  src/csv.cpp
  src/logging.cpp
  src/signals.cpp
  src/system.cpp)
target_include_directories(amsys_util PUBLIC include)
target_compile_options(amsys_util PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_util PUBLIC spdlog::spdlog CLI11::CLI11 yaml-cpp Threads::Threads)
# The checkout the project was built from: where shipped_file() finds deploy/config/ for a build
# folder outside the checkout.
target_compile_definitions(amsys_util PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
