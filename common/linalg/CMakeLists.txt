# Offline dense linear algebra (Lyapunov, CARE, matrix exponential, eigenvalues) for the
# controller design and the estimator's gains. Run when a profile is loaded, never per step. Its
# one translation unit is the project's only instantiation of Eigen's eigen solver, the slowest
# template to compile (about 14 s at -O2); call linalg::eigenvalues() rather than EigenSolver.
add_library(amsys_linalg src/linalg.cpp)
target_include_directories(amsys_linalg PUBLIC include)
target_compile_options(amsys_linalg PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_linalg PUBLIC Eigen3::Eigen)
