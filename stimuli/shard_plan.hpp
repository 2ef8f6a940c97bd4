// Sizing a sharded generation: what each `apparatus generate --shard I/N` task of a cluster job
// array will make, and how much memory and time to ask the scheduler for.
//
// Per shard (the partition generateSet makes, stimuli::assignShards):
//   stimuli         stimuli of the shard
//   renders         distinct base renders among them (stimuli that differ only in their
//                   manipulations share one render, stimuli/synthesize.hpp)
//   frames          frames written (each stimulus's animation frames; preview keeps a few)
//   pixels          rendered pixels, over every rendered frame of every render: frames of one
//                   pose share a render (renderer::poseFrame; a rock of 48 frames renders 25)
//   sampleBudget    pixels x max samples per pixel: the most camera samples adaptive sampling
//                   may take (preview caps spp at 64 and quarters each side)
//   expectedSamples sampleBudget x the fraction of it the probe renders used
//   memoryBytes     peak resident memory, from the model below
//   seconds         expected wall time; maxSeconds: with the whole budget (0 without a rate)
//
// Memory model (bytes; C = film channels: 13 + 3 x layers, x 4 bytes a float):
//   kProcessBytes                                  program, Embree, TBB, the font, buffers
//                                                  (a preview of the tiny cluster protocol
//                                                  peaks at 37-40 MiB resident)
//   + largest light probe   texels x 32            RGB float + sampling distributions
//   + exposure probe        renders(all) x 64 x 64 x 16   RGBA of frame 0 of every render,
//                                                  held at once by every shard (set-percentile
//                                                  exposure only, computeSetExposure)
//   + jobs x largest render:
//        poses x pixels x C x 4                    every rendered frame, held until written
//        + pixels x C x 4 x 3                      film, its accumulators, a manipulated copy
//        + geometry                                 blob/sphere: 16 MiB; mesh: 12 x file size
// Time model: (renders x (scene build + frame set-up) + the exposure pass's scene builds) /
// cores + expected samples / (rate x cores), plus the exposure pass's samples (every render of
// the protocol once more at 64 px, 16 spp). The rate, the two set-up times (core-seconds) and
// the spp fraction come from up to three probe renders (first, last and middle distinct render
// of the expansion): each builds its scene and its full-size set-up (the probe tables built, not
// read from this machine's disk cache, since the cluster's may be cold), then renders frame 0 at
// its own size up to 512 px wide with the run's own sampling settings on one core. Or the rate
// is given (the cluster's nodes may be faster or slower).
//
// The job request (`request*`) covers the largest shard with a margin: memory x 1.25 rounded
// up to 64 MiB; time x `timeMargin` but at most maxSeconds x 1.25, in whole minutes, at least
// `minMinutes`. A task killed at its limit loses only the stimulus it was making: submitting
// that task again (--array=I) resumes its shard folder.
#pragma once

#include "protocols/protocol.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace apparatus::stimuli {

inline constexpr std::uint64_t kProcessBytes = 64ull << 20;

struct ShardPlanOptions {
  int shards = 1;
  bool preview = false;
  int jobs = 1;                     // stimuli made at the same time in a task (generate --jobs)
  int cores = 1;                    // cores per task (generate --threads)
  bool probe = true;                // measure rate and spp fraction with small renders
  double samplesPerCoreSecond = 0;  // > 0: use this rate instead of probing
  double timeMargin = 2;
  int minMinutes = 2;
};

struct ShardEstimate {
  int index = 0;  // 1-based; 0 for the whole protocol
  int stimuli = 0;
  int renders = 0;
  int frames = 0;
  std::uint64_t pixels = 0;
  std::uint64_t sampleBudget = 0;
  std::uint64_t expectedSamples = 0;
  std::uint64_t memoryBytes = 0;
  double seconds = 0;
  double maxSeconds = 0;
};

struct ShardPlan {
  std::vector<ShardEstimate> shards;
  ShardEstimate total;              // the protocol unsharded, one task
  double samplesPerCoreSecond = 0;  // measured or given; 0 when unknown
  double sceneSeconds = 0;          // measured scene build per render (geometry, light probe)
  double setupSeconds = 0;          // measured frame set-up per render (probe tables, clear sides)
  double sppFraction = 1;           // of the spp budget, largest over the probes
  std::string rateSource;           // how the rate was obtained
  std::uint64_t requestMemoryBytes = 0;
  int requestMinutes = 0;
  int largestShard = 0;  // index of the shard with the largest estimates
};

// Throws Error("plan.bad-option") for shards, jobs or cores below 1. Shards left empty by the
// partition are reported as such (their task ends at once).
ShardPlan planShards(const protocols::Protocol& protocol, const ShardPlanOptions& options);

}  // namespace apparatus::stimuli
