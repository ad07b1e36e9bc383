#include "firmware/comms/nearby_nav_filter.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <spdlog/spdlog.h>

#include <limits>

#include "firmware/executive/neighbourhood.hpp"
#include "flotilla.h"

namespace flotilla {

using eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr const char* kNavTypeName = "flotilla::msg::NavState";

std::string decimal(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// A finite or infinite number; false for anything else (and NaN).
bool parse_number(const char* text, double& value) {
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  value = std::strtod(text, &end);
  return end != text && *end == '\0' && !std::isnan(value);
}

}  // namespace

std::vector<std::string> nearby_filter_parameters(double cx_m, double cy_m, double radius_m) {
  return {decimal(cx_m), decimal(cy_m), decimal(radius_m)};
}

void NearbyNavFilter::set(double cx_m, double cy_m, double radius_m) {
  cx_m_.store(cx_m);
  cy_m_.store(cy_m);
  radius_m_.store(radius_m);
}

bool NearbyNavFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*info*/,
                               const GUID_t& /*reader*/) const {
  const double radius_m = radius_m_.load();
  if (std::isinf(radius_m)) return true;
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload.data), payload.length);
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  msg::NavState nav;
  try {
    cdr.read_encapsulation();
    nav.deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return true;  // not a NavState the reader can decode: its validation counts it
  }
  const double x = nav.eta()[0];
  const double y = nav.eta()[1];
  if (!std::isfinite(x) || !std::isfinite(y)) return true;
  return Neighbourhood::within(x - cx_m_.load(), y - cy_m_.load(), radius_m);
}

ReturnCode_t NearbyNavFilterFactory::create_content_filter(const char* filter_class_name, const char* type_name,
                                                          const eprosima::fastdds::dds::TopicDataType* /*data_type*/,
                                                          const char* /*filter_expression*/,
                                                          const ParameterSeq& filter_parameters,
                                                          eprosima::fastdds::dds::IContentFilter*& filter_instance) {
  if (std::strcmp(filter_class_name, kNearbyFilterClass) != 0 || std::strcmp(type_name, kNavTypeName) != 0 ||
      filter_parameters.length() != 3) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  double cx = 0.0, cy = 0.0, radius = 0.0;
  if (!parse_number(filter_parameters[0], cx) || !parse_number(filter_parameters[1], cy) ||
      !parse_number(filter_parameters[2], radius) || !std::isfinite(cx) || !std::isfinite(cy) || radius < 0.0) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  auto* filter = filter_instance != nullptr ? dynamic_cast<NearbyNavFilter*>(filter_instance) : new NearbyNavFilter;
  if (filter == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  filter->set(cx, cy, radius);
  filter_instance = filter;
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t NearbyNavFilterFactory::delete_content_filter(const char* filter_class_name,
                                                          eprosima::fastdds::dds::IContentFilter* filter_instance) {
  if (std::strcmp(filter_class_name, kNearbyFilterClass) != 0 || filter_instance == nullptr)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  delete dynamic_cast<NearbyNavFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

bool NearbyNavSubscription::create(eprosima::fastdds::dds::DomainParticipant* participant,
                                   eprosima::fastdds::dds::Topic* nav, std::int32_t vessel_id,
                                   const Neighbourhood& neighbourhood, std::string& error) {
  neighbourhood_ = neighbourhood;
  if (!participant->register_content_filter_factory(kNearbyFilterClass, &factory_)) {
    error = "cannot register the NavState neighbourhood filter";
    return false;
  }
  if (!neighbourhood.limited()) return true;
  filtered_ = participant->create_contentfilteredtopic(
      std::string(nav->get_name()) + "/nearby-" + std::to_string(vessel_id), nav, kNearbyFilterExpression,
      nearby_filter_parameters(0.0, 0.0, std::numeric_limits<double>::infinity()), kNearbyFilterClass);
  if (filtered_ == nullptr) error = "cannot create the NavState neighbourhood filter";
  return filtered_ != nullptr;
}

eprosima::fastdds::dds::TopicDescription* NearbyNavSubscription::topic(eprosima::fastdds::dds::Topic* nav) const {
  if (filtered_ != nullptr) return filtered_;
  return nav;
}

bool NearbyNavSubscription::due(double x_m, double y_m) const {
  return filtered_ != nullptr &&
         !(centred_ && Neighbourhood::within(x_m - cx_m_, y_m - cy_m_, neighbourhood_.recentre_distance_m()));
}

void NearbyNavSubscription::follow(double x_m, double y_m) {
  if (!due(x_m, y_m)) return;
  if (filtered_->set_expression_parameters(nearby_filter_parameters(x_m, y_m, neighbourhood_.filter_radius_m())) !=
      ReturnCode_t::RETCODE_OK) {
    spdlog::warn("the NavState neighbourhood filter could not move to ({:.2f}, {:.2f}) m", x_m, y_m);
    return;
  }
  centred_ = true;
  cx_m_ = x_m;
  cy_m_ = y_m;
  ++recentres_;
}

}  // namespace flotilla
