#include "common/dds/reader_waitset.hpp"

#include <cmath>

namespace flotilla::dds {

using namespace eprosima::fastdds::dds;

ReaderWaitSet::ReaderWaitSet() { waitset_.attach_condition(wake_); }

ReaderWaitSet::~ReaderWaitSet() { detach_all(); }

void ReaderWaitSet::add(DataReader* reader) {
  ReadCondition* condition = reader->create_readcondition(NOT_READ_SAMPLE_STATE, ANY_VIEW_STATE, ANY_INSTANCE_STATE);
  if (condition == nullptr) return;
  waitset_.attach_condition(*condition);
  conditions_.emplace_back(reader, condition);
}

void ReaderWaitSet::wait(double timeout_s) {
  ConditionSeq active;
  const double whole = std::floor(timeout_s);
  waitset_.wait(active, eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(whole),
                                                       static_cast<std::uint32_t>((timeout_s - whole) * 1e9)));
  if (wake_.get_trigger_value()) wake_.set_trigger_value(false);
}

void ReaderWaitSet::wake() { wake_.set_trigger_value(true); }

void ReaderWaitSet::detach_all() {
  for (auto& [reader, condition] : conditions_) {
    waitset_.detach_condition(*condition);
    reader->delete_readcondition(condition);
  }
  conditions_.clear();
}

}  // namespace flotilla::dds
