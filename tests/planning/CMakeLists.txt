losae_test(NAME planner_test SOURCES planner_test.cc DEPS losae::planning_core LABEL unit)
losae_test(NAME solver_property_test SOURCES solver_property_test.cc
           DEPS losae::planning_core losae::planning_testing LABEL unit TIMEOUT 300)
