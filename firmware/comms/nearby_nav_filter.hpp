// The middleware's side of a limited neighbourhood (firmware/executive/neighbourhood.hpp): a Fast
// DDS custom content filter on the NavState topic that passes a state sent from within a radius
// of a centre. Every vessel registers the factory on its participant, so that the vessels'
// NavState writers evaluate their readers' filters before sending (writer-side filtering: a
// filtered-out reader gets no data, at most a GAP when the topic is reliable), and a reader's own
// filter drops what an unfiltered writer sends. The centre and radius are the filter's three
// parameters ("cx", "cy", "radius" in metres, as decimal text); a reader moves its centre with
// ContentFilteredTopic::set_expression_parameters, which Fast DDS announces to the writers.
// A state whose position is not finite passes: validation rejects and counts it.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include "firmware/executive/neighbourhood.hpp"

namespace flotilla {

inline constexpr const char* kNearbyFilterClass = "FLOTILLA_NEARBY";
inline constexpr const char* kNearbyFilterExpression = "position within radius of (cx, cy)";  // not empty: empty passes all

// The filter's parameters for a centre and radius (radius infinite: every state passes).
std::vector<std::string> nearby_filter_parameters(double cx_m, double cy_m, double radius_m);

// Fast DDS's filter interfaces have no virtual destructor; the factory deletes what it made as
// its own type.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class NearbyNavFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& info, const GUID_t& reader) const override;
  // Updated in place: Fast DDS evaluates while a reader's update may run on another thread.
  void set(double cx_m, double cy_m, double radius_m);

 private:
  std::atomic<double> cx_m_{0.0};
  std::atomic<double> cy_m_{0.0};
  std::atomic<double> radius_m_{0.0};
};

// Creates NearbyNavFilters for the NavState type only; lives as long as the participant it is
// registered on.
class NearbyNavFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};
#pragma GCC diagnostic pop

// A vessel's NavState subscription by neighbourhood: the factory on its participant and, when the
// neighbourhood is limited, the content-filtered topic whose centre follows the vessel.
class NearbyNavSubscription {
 public:
  // Registers the factory (every vessel: its NavState writer evaluates the others' filters); when
  // limited, creates the filtered topic over `nav`, passing everything until the first centre.
  bool create(eprosima::fastdds::dds::DomainParticipant* participant, eprosima::fastdds::dds::Topic* nav,
              std::int32_t vessel_id, const Neighbourhood& neighbourhood, std::string& error);
  // What the NavState reader subscribes to: the filtered topic, or `nav` itself.
  eprosima::fastdds::dds::TopicDescription* topic(eprosima::fastdds::dds::Topic* nav) const;
  // The vessel is at (x, y): the centre moves there once it is recentre_distance away (receive
  // thread: never in a reader's listener, where the filter's update could wait on discovery).
  void follow(double x_m, double y_m);
  bool due(double x_m, double y_m) const;  // would follow(x, y) move the centre?
  bool limited() const { return filtered_ != nullptr; }
  std::uint64_t recentres() const { return recentres_; }

 private:
  NearbyNavFilterFactory factory_;  // outlives the participant it is registered on
  eprosima::fastdds::dds::ContentFilteredTopic* filtered_ = nullptr;
  Neighbourhood neighbourhood_;
  bool centred_ = false;
  double cx_m_ = 0.0;
  double cy_m_ = 0.0;
  std::uint64_t recentres_ = 0;
};

}  // namespace flotilla
