# Registration stage: SPR, MLLE, spline resampling + Ceres inextensibility, initialisation.
find_package(Ceres REQUIRED)
add_library(ropetrack_registration STATIC
  status.cpp mlle.cpp spr.cpp postprocess.cpp initialization.cpp registration.cpp)
add_library(ropetrack::registration ALIAS ropetrack_registration)
target_link_libraries(ropetrack_registration PUBLIC ropetrack_estimator_core PRIVATE Ceres::ceres)
ropetrack_warnings(ropetrack_registration)
