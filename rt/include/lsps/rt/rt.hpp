// Umbrella header of the real-time core.
#pragma once

#include "lsps/rt/capacity.hpp"
#include "lsps/rt/clock.hpp"
#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/executor.hpp"
#include "lsps/rt/executor_model.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/rt/latency_stats.hpp"
#include "lsps/rt/periodic_loop.hpp"
#include "lsps/rt/policy_params.hpp"
#include "lsps/rt/realtime.hpp"
#include "lsps/rt/rng.hpp"
#include "lsps/rt/rollout_record.hpp"
#include "lsps/rt/sampling.hpp"
#include "lsps/rt/spsc_queue.hpp"
#include "lsps/rt/status.hpp"
#include "lsps/rt/triple_buffer.hpp"
