// One thread waits on several DataReaders: a WaitSet with a ReadCondition per reader and a
// GuardCondition to wake it for shutdown. Detaches and deletes its conditions before the readers
// go (Fast DDS 2.9 refuses to delete a reader that still has a ReadCondition).
#pragma once

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/ReadCondition.hpp>
#include <vector>

namespace flotilla::dds {

class ReaderWaitSet {
 public:
  ReaderWaitSet();
  ~ReaderWaitSet();
  ReaderWaitSet(const ReaderWaitSet&) = delete;
  ReaderWaitSet& operator=(const ReaderWaitSet&) = delete;

  void add(eprosima::fastdds::dds::DataReader* reader);
  // Blocks until a reader has unread samples, wake() was called, or the timeout passed.
  void wait(double timeout_s);
  void wake();  // from any thread
  void detach_all();

 private:
  eprosima::fastdds::dds::WaitSet waitset_;
  eprosima::fastdds::dds::GuardCondition wake_;
  std::vector<std::pair<eprosima::fastdds::dds::DataReader*, eprosima::fastdds::dds::ReadCondition*>> conditions_;
};

}  // namespace flotilla::dds
