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
  # pybullet's default step, 1/240 s, one internal step per call and no substeps: the joint
  # impedance is implicit in Bullet's solver, so the grasp holds at the user's step. Once in the
  # example's world, once in a world left at Bullet's defaults (its GJK contacts, 10 iterations).
  add_test(NAME example.embed_in_bullet_240hz
           COMMAND embed_in_bullet ${PROJECT_SOURCE_DIR}/assets/hands --step 0.004166666666666667
                   --frame 0.004166666666666667 --max-translation-mm 2)
  add_test(NAME example.embed_in_bullet_240hz_plain_world
           COMMAND embed_in_bullet ${PROJECT_SOURCE_DIR}/assets/hands --step 0.004166666666666667
                   --frame 0.004166666666666667 --plain-world --max-translation-mm 2)
  set_tests_properties(example.embed_in_bullet_240hz example.embed_in_bullet_240hz_plain_world
                       PROPERTIES LABELS "example" TIMEOUT 120)
endif()
