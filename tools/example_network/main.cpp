// Scores a batch of (blank) 15-channel grasp images with seeded random
// weights through an installed Dome: the smallest complete embedding.
#include <dome/engine/network.hpp>
#include <dome/models/models.hpp>
#include <dome/weights/weight_file.hpp>
#include <iostream>

int main() {
  const dome::ModelDesc model = dome::models::lenet(15, false);
  const dome::WeightFile weights = dome::random_weights(model, 1);
  dome::Network net(model, weights.tensors, {/*threads=*/2});
  dome::Tensor images({8, 15, 60, 60}), logits;
  images.fill(0.f);
  net.run(images, logits);
  std::cout << "isa " << dome::isa_name(net.isa())
            << ", score of image 0: " << logits[1] - logits[0] << "\n";
  return logits.shape() == dome::Shape{8, 2} ? 0 : 1;
}
