# Offline dense linear algebra (Lyapunov, CARE, matrix exponential, eigenvalues) for the
# controller design and the estimator's gains. Run when a profile is loaded, never per step. One
# translation unit instantiates Eigen's eigen solver and matrix functions for the whole project:
# they are the slowest templates to compile.
add_library(amsys_linalg src/linalg.cpp)
target_include_directories(amsys_linalg PUBLIC include)
target_compile_options(amsys_linalg PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_linalg PUBLIC Eigen3::Eigen)
