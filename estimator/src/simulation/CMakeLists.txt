# Dynamical simulation (paper III.C): Bullet capsule rope + feedback linearization.
# Bullet (double precision) and its staged inverse-dynamics headers are PRIVATE: public headers
# include no Bullet, so dependants need neither the staged headers nor BT_USE_DOUBLE_PRECISION.
include(BulletInverseDynamics)

add_library(ropetrack_simulation STATIC
  chain_ik.cpp
  bullet_rope.cpp
  feedback_linearization.cpp
  rope_sim.cpp)
add_library(ropetrack::simulation ALIAS ropetrack_simulation)
target_link_libraries(ropetrack_simulation PUBLIC ropetrack_estimator_core PRIVATE ropetrack::bullet_id)
ropetrack_warnings(ropetrack_simulation)
