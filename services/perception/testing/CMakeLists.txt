# Rendered scenes with ground truth, for the perception tests and benchmark.
losae_library(NAME perception_scenes SOURCES rendered_scene.cc
              DEPS losae::perception_core losae::sim_render losae::geometry)
