#pragma once

// Values outside the range table's rows (proto/field_ranges.h) for every numeric field reachable
// from a message type, and a way to set one into a message: the bad-input tests walk them
// through a job config, ramone-episode --params and a worker's task.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "proto/field_ranges.h"

namespace ramone::test {

// One numeric field at one path from the root, and its row.
struct FieldAt {
  std::vector<const google::protobuf::FieldDescriptor*> path;  // root's field first
  std::string name;  // as an error names it: "speed_overrides[0].cmaes.lambda"
  wire::FieldRange row;
};

// A value for one field: out of its row (kind below, above, nan, inf) or inside it (good).
struct BadValue {
  std::vector<const google::protobuf::FieldDescriptor*> path;
  std::string name;
  std::string kind;
  double value = 0;
};

// Every numeric field reachable from `type` that has a row (each path once; repeated fields at
// index 0), skipping paths through a field in `skip` (full names).
inline void CollectFields(const google::protobuf::Descriptor* type,
                          std::vector<const google::protobuf::FieldDescriptor*> prefix,
                          const std::string& name_prefix, const wire::FieldRange* bound,
                          const std::vector<std::string>& skip, std::vector<FieldAt>* out) {
  using FD = google::protobuf::FieldDescriptor;
  if (prefix.size() > 6) return;
  for (int i = 0; i < type->field_count(); ++i) {
    const FD* f = type->field(i);
    if (std::find(skip.begin(), skip.end(), f->full_name()) != skip.end()) continue;
    auto path = prefix;
    path.push_back(f);
    const std::string name = name_prefix + f->name() + (f->is_repeated() ? "[0]" : "");
    const wire::FieldRange* own = wire::FindFieldRange(f->full_name());
    if (f->cpp_type() == FD::CPPTYPE_MESSAGE) {
      const bool uniform = f->message_type()->full_name() == "ramone.pb.UniformRange";
      CollectFields(f->message_type(), path, name + ".", uniform ? own : nullptr, skip, out);
    } else if (f->cpp_type() != FD::CPPTYPE_ENUM && f->cpp_type() != FD::CPPTYPE_BOOL &&
               f->cpp_type() != FD::CPPTYPE_STRING) {
      const wire::FieldRange* r = own != nullptr ? own : bound;
      if (r != nullptr) out->push_back({path, name, *r});
    }
  }
}

inline std::vector<FieldAt> FieldsOf(const google::protobuf::Descriptor* type,
                                     const std::vector<std::string>& skip = {}) {
  std::vector<FieldAt> out;
  CollectFields(type, {}, "", nullptr, skip, &out);
  return out;
}

// Below the row, above it, NaN and +infinity, each where the field's type can hold the value
// (an unsigned field holds nothing below 0; an integer no NaN; a 64-bit one nothing past 2^63).
inline std::vector<BadValue> BadValuesOf(const FieldAt& at) {
  using FD = google::protobuf::FieldDescriptor;
  const FD* f = at.path.back();
  const wire::FieldRange& r = at.row;
  const bool floating = f->cpp_type() == FD::CPPTYPE_DOUBLE || f->cpp_type() == FD::CPPTYPE_FLOAT;
  double type_lo = -1e300, type_hi = 1e300;
  switch (f->cpp_type()) {
    case FD::CPPTYPE_INT32:
      type_lo = std::numeric_limits<std::int32_t>::min();
      type_hi = std::numeric_limits<std::int32_t>::max();
      break;
    case FD::CPPTYPE_UINT32:
      type_lo = 0;
      type_hi = std::numeric_limits<std::uint32_t>::max();
      break;
    case FD::CPPTYPE_INT64:
      type_lo = -9.2e18;
      type_hi = 9.2e18;
      break;
    case FD::CPPTYPE_UINT64:
      type_lo = 0;
      type_hi = 1.8e19;
      break;
    default:
      break;
  }
  const double below = r.lo_open  ? r.lo
                       : floating ? r.lo - std::max(std::abs(r.lo), 1e-3) * 0.5
                                  : r.lo - 1;
  const double above = r.hi_open  ? r.hi
                       : floating ? r.hi + std::max(std::abs(r.hi), 1e-3) * 0.5
                                  : r.hi + 1;
  std::vector<BadValue> out;
  if (below >= type_lo) out.push_back({at.path, at.name, "below", below});
  if (above <= type_hi) out.push_back({at.path, at.name, "above", above});
  if (floating) {
    out.push_back({at.path, at.name, "nan", std::nan("")});
    out.push_back({at.path, at.name, "inf", std::numeric_limits<double>::infinity()});
  }
  return out;
}

inline std::vector<BadValue> BadValuesOf(const google::protobuf::Descriptor* type,
                                         const std::vector<std::string>& skip = {}) {
  std::vector<BadValue> out;
  for (const FieldAt& at : FieldsOf(type, skip)) {
    for (BadValue& b : BadValuesOf(at)) out.push_back(std::move(b));
  }
  return out;
}

// A value inside the row: its closed end, else the middle.
inline double GoodValue(const wire::FieldRange& r) {
  if (!r.lo_open) return r.lo;
  if (!r.hi_open) return r.hi;
  return 0.5 * (r.lo + r.hi);
}

// Sets `bad` into `root` (creating the messages on its path; a repeated message or number gets
// one element).
inline void SetBadValue(google::protobuf::Message* root, const BadValue& bad) {
  using FD = google::protobuf::FieldDescriptor;
  google::protobuf::Message* m = root;
  for (std::size_t k = 0; k + 1 < bad.path.size(); ++k) {
    const FD* f = bad.path[k];
    const auto* r = m->GetReflection();
    if (f->is_repeated()) {
      m = r->FieldSize(*m, f) > 0 ? r->MutableRepeatedMessage(m, f, 0) : r->AddMessage(m, f);
    } else {
      m = r->MutableMessage(m, f);
    }
  }
  const FD* f = bad.path.back();
  const auto* r = m->GetReflection();
  const double v = bad.value;
  if (f->is_repeated()) r->ClearField(m, f);
  switch (f->cpp_type()) {
    case FD::CPPTYPE_INT32:
      f->is_repeated() ? r->AddInt32(m, f, static_cast<std::int32_t>(v))
                       : r->SetInt32(m, f, static_cast<std::int32_t>(v));
      break;
    case FD::CPPTYPE_UINT32:
      f->is_repeated() ? r->AddUInt32(m, f, static_cast<std::uint32_t>(v))
                       : r->SetUInt32(m, f, static_cast<std::uint32_t>(v));
      break;
    case FD::CPPTYPE_INT64:
      f->is_repeated() ? r->AddInt64(m, f, static_cast<std::int64_t>(v))
                       : r->SetInt64(m, f, static_cast<std::int64_t>(v));
      break;
    case FD::CPPTYPE_UINT64:
      f->is_repeated() ? r->AddUInt64(m, f, static_cast<std::uint64_t>(v))
                       : r->SetUInt64(m, f, static_cast<std::uint64_t>(v));
      break;
    case FD::CPPTYPE_FLOAT:
      f->is_repeated() ? r->AddFloat(m, f, static_cast<float>(v))
                       : r->SetFloat(m, f, static_cast<float>(v));
      break;
    default:
      f->is_repeated() ? r->AddDouble(m, f, v) : r->SetDouble(m, f, v);
      break;
  }
}

// A message of `type` with every numeric field that has a row set inside it (one element per
// repeated field): a bad value set into it is the only one, so the first error must name it.
inline std::unique_ptr<google::protobuf::Message> GoodMessage(
    const google::protobuf::Descriptor* type, const std::vector<std::string>& skip = {}) {
  std::unique_ptr<google::protobuf::Message> m(
      google::protobuf::MessageFactory::generated_factory()->GetPrototype(type)->New());
  for (const FieldAt& at : FieldsOf(type, skip)) {
    SetBadValue(m.get(), {at.path, at.name, "good", GoodValue(at.row)});
  }
  return m;
}

}  // namespace ramone::test
