# examples/embed_in_bullet.cpp: the embedding API in a user's own Bullet world, built and run as
# a test (label "example") that fails when the grasp is not held.
add_executable(embed_in_bullet embed_in_bullet.cpp)
target_link_libraries(embed_in_bullet PRIVATE bigrasp::plugin bigrasp_warnings)
if(BIGRASP_BUILD_TESTS)
  add_test(NAME example.embed_in_bullet
           COMMAND embed_in_bullet ${PROJECT_SOURCE_DIR}/assets/hands)
  # The program exits 1 when the ball is not held (the validator's HoldThresholds), so the test
  # fails then. It steps in 1/60 s frames of 1 ms sub-steps, so the joint torques of one
  # sub-step must not pile up over the sub-steps of one stepSimulation call.
  set_tests_properties(example.embed_in_bullet PROPERTIES LABELS "example" TIMEOUT 120)
endif()
