#pragma once
// Scene options of the synthetic scene tests: no depth or colour noise, `truth_nodes` truth nodes.
#include "ropetrack/synthetic/scene.hpp"

inline ropetrack::synthetic::SceneOptions clean_options(int truth_nodes = 50) {
  ropetrack::synthetic::SceneOptions o;
  o.depth_noise = false;
  o.color_noise = false;
  o.truth_nodes = truth_nodes;
  return o;
}
