losae_test(NAME offline_scorer_test SOURCES offline_scorer_test.cc
           DEPS losae::reasoning_core losae::world LABEL unit)
