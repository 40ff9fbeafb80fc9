#pragma once
//! The learned targets between sharc_node's services and its control loop: teach, forget and save are
//! requests the loop answers (only the loop touches the Controller), and the learned places go into
//! each cycle's snapshot for ~status and the markers. Loop side noexcept and allocation-free.

#include "snapshot.hpp"

#include "sharc/controller.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace sharc::ros1 {

//! A request the loop answers: the requester stores a new sequence number in `request`; the loop
//! writes `reply` (and whatever else the request returns) and then stores the same number in
//! `reply_seq` (release), which the requester waits for (acquire). One requester at a time: the
//! services run on the spinner thread.
struct LoopRequest {
  std::atomic<std::uint32_t> request{0};
  std::atomic<std::uint32_t> reply_seq{0};
  std::atomic<int> reply{0};
  std::uint32_t handled = 0;   //!< loop side: the last sequence number answered
  std::uint32_t issued = 0;    //!< requester side: the last sequence number stored

  //! Loop side: true once per new request.
  bool take() noexcept {
    const std::uint32_t seq = request.load(std::memory_order_acquire);
    if (seq == handled) return false;
    handled = seq;
    return true;
  }
  void answer(int value) noexcept {
    reply.store(value, std::memory_order_relaxed);
    reply_seq.store(handled, std::memory_order_release);
  }
  //! Requester side: asks and waits up to `timeout_s`; false if the loop did not answer in time.
  bool ask(double timeout_s) {
    const std::uint32_t seq = ++issued;
    request.store(seq, std::memory_order_release);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (reply_seq.load(std::memory_order_acquire) != seq) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return true;
  }
};

//! The loop's answers to the target services.
enum class TargetReply : int {
  Done = 0,
  GivenOnly,    //!< targets.source is given: a learned place would never be a candidate
  NoPose,       //!< teach: no valid measured pose yet
  Refused,      //!< teach: the core refused the position (non-finite or beyond 1 km)
};

//! What the loop answers a save request with: the store's places as they are saved.
struct SavedPlaces {
  std::array<LearnedPlace, kMaxCandidates> places{};
  std::size_t count = 0;
};

class TargetRequests {
 public:
  LoopRequest teach, forget, save;
  SavedPlaces saved;  //!< written by the loop before it answers `save`; read by the requester after
  Vec3 taught{Vec3::Zero()};          //!< the position taught, written before `teach` is answered
  std::size_t learned_candidates = 0; //!< promoted places after a teach

  //! Loop side, once per cycle before update(): answers what was asked. `started`: the controller has
  //! run on a valid measured pose (there is a pose to teach); `measured`: the newest pose it ran on.
  void apply(Controller& controller, bool started, const Vec3& measured) noexcept {
    const bool given_only = controller.config().targets.source == TargetSource::Given;
    if (teach.take()) {
      TargetReply r = TargetReply::Done;
      if (given_only) r = TargetReply::GivenOnly;
      else if (!started) r = TargetReply::NoPose;
      else if (!controller.teach_target()) r = TargetReply::Refused;
      taught = measured;
      learned_candidates = controller.learned_targets().num_candidates();
      teach.answer(static_cast<int>(r));
    }
    if (forget.take()) {
      const auto forgotten = static_cast<int>(controller.learned_targets().size());
      controller.forget_learned_targets();
      forget.answer(forgotten);
    }
    if (save.take()) {
      saved.count = controller.learned_targets().save(std::span<LearnedPlace>(saved.places));
      save.answer(static_cast<int>(saved.count));
    }
  }
};

//! The learned places into the snapshot, and which of the candidates are learned ones.
inline void copy_learned(const Controller& controller, CycleSnapshot& snap) noexcept {
  const std::span<const PlaceState> places = controller.learned_targets().places();
  snap.num_learned = places.size() < kMaxCandidates ? places.size() : kMaxCandidates;
  for (std::size_t i = 0; i < snap.num_learned; ++i) snap.learned_places[i] = places[i];
  for (std::size_t i = 0; i < snap.num_candidates; ++i) snap.candidate_copies[i].learned = controller.candidate_learned(i);
}

}  // namespace sharc::ros1
