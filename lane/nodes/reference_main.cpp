// fjr-reference: the reference role of one lane as a DDS node (see lane/fjr/lane/lane.hpp).
#include "fjr/lane/lane.hpp"

int main(int argc, char** argv) {
  return fjr::node_main(fjr::NodeRole::reference, argc, argv);
}
