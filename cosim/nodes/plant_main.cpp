// fjr-plant: the plant role of one lane as a DDS node (see cosim/fjr/cosim/lane.hpp).
#include "fjr/cosim/lane.hpp"

int main(int argc, char** argv) {
  return fjr::node_main(fjr::NodeRole::plant, argc, argv);
}
