// Network: a ModelDesc compiled for one ISA with its weights repacked once,
// run on batches of any size.
//
// Execution plan. The layers up to the first fully connected layer run per
// image: conv (+ReLU) (+2x2 max pool) are fused into one step that keeps the
// image's activations in per-thread scratch (cache resident), and images are
// spread over the thread pool. The fully connected layers and the output
// activations then run over the whole batch, their output columns spread
// over the pool. Every output is computed by the same instructions in the
// same order whatever the batch size, the way the batch is split and the
// thread count, so results are bit-identical across all of them.
//
// Memory. The workspace is sized at the first call for a batch size and
// reused: later calls with that batch size or a smaller one allocate nothing.
// A Network is not safe to run from two threads at once; copy it (the packed
// weights are shared, the workspace is not).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dome/engine/isa.hpp"
#include "dome/engine/model_desc.hpp"
#include "dome/engine/tensor.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome {

// How the 5x5 stride-1 unpadded convolutions run on the SIMD paths: Auto
// picks Winograd F(4x4, 5x5) where it pays (enough channels: conv2 of every
// built-in model) and the direct kernel elsewhere; Direct and Winograd force
// one (Winograd: every such convolution). The scalar path always runs the
// reference kernel.
enum class ConvAlgo { Auto, Direct, Winograd };
const char* conv_algo_name(ConvAlgo algo);
ConvAlgo conv_algo_from_name(const std::string& name);  // throws dome::Error
// DOME_CONV=auto|direct|winograd if set (for A/B runs), else Auto. Read at
// every call, so a program may change it between networks.
ConvAlgo conv_algo_from_env();

struct NetworkOptions {
  int threads = 0;         // <= 0: all hardware threads
  Isa isa = active_isa();  // which kernels to run
  // Opt-in: run the convolutions with bfloat16 operands and fp32 sums
  // (engine/kernels/bf16.hpp), about twice as fast, results within bf16
  // rounding of fp32. Used only with isa = Avx512 on a CPU with avx512_bf16;
  // otherwise ignored (bf16() says which).
  bool bf16 = false;
  // Winograd takes precedence over bf16 for the convolutions it runs.
  ConvAlgo conv = conv_algo_from_env();
};

class Network {
 public:
  // weights: canonical tensors by name ("conv1.weight" OIHW, "fc1.weight" OI,
  // "<layer>.bias"); shapes are checked against the model.
  Network(const ModelDesc& model, const std::map<std::string, Tensor>& weights,
          const NetworkOptions& options = {});
  ~Network();
  Network(const Network& other);
  Network& operator=(const Network&) = delete;
  Network(Network&&) noexcept;

  // input: {N, C, H, W} (or {C, H, W} for one image); output becomes
  // {N, outputs}. Throws dome::Error if the input shape does not match.
  void run(const Tensor& input, Tensor& output);

  const ModelDesc& model() const;
  Isa isa() const;
  bool bf16() const;      // true if some convolution runs in bf16
  bool winograd() const;  // true if some convolution runs Winograd
  int threads() const;
  void set_threads(int threads);  // rebuilds the pool
  Shape input_shape() const;      // per image {C, H, W}
  int output_size() const;

  struct Plan;

 private:
  std::shared_ptr<const Plan> plan_;
  struct Workspace;
  std::unique_ptr<Workspace> ws_;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace dome
