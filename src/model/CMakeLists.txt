target_sources(kcgmm PRIVATE
  rotation.cpp
  shape.cpp
  model.cpp
  pose.cpp
  kinematics.cpp)
kcgmm_add_test(rotation_test rotation_test.cpp)
kcgmm_add_test(kinematics_test kinematics_test.cpp)
