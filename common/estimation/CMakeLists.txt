# State estimators (lpf pseudo-derivative, per-axis Kalman filter with known input). No DDS; the
# controller runs one inside its step and the estimator service wraps the same class.
add_library(amsys_estimation src/estimator.cpp)
target_include_directories(amsys_estimation PUBLIC include)
target_compile_options(amsys_estimation PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_estimation PUBLIC Eigen3::Eigen amsys_model PRIVATE amsys_linalg)
