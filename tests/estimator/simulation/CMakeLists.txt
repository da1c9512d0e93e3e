ropetrack_add_test(simulation_test
  SOURCES chain_ik_test.cpp inverse_dynamics_test.cpp rope_sim_test.cpp sim_property_test.cpp
  LIBS ropetrack_simulation ropetrack::bullet_id)
# inverse_dynamics_test.cpp checks the private Bullet wrapper directly.
target_include_directories(simulation_test PRIVATE ${PROJECT_SOURCE_DIR}/estimator/src/simulation)
