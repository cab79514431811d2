// How a ROS parameter's value type is named in error messages ("parameter ~num_envs is a number
// (2.5) but must be an integer"), the same words in the trainer and the env server.
//
// A template over the value type rather than a function of XmlRpc::XmlRpcValue, so that this
// package stays free of ROS headers: the nodes instantiate it with XmlRpcValue, whose Type
// enumerators (TypeBoolean, ...) it names; the test uses a stand-in with the same members.
#pragma once

namespace cemsac::common {

template <class Value>
const char* paramTypeName(const Value& v) {
  switch (v.getType()) {
    case Value::TypeBoolean:
      return "a boolean";
    case Value::TypeInt:
      return "an integer";
    case Value::TypeDouble:
      return "a number";
    case Value::TypeString:
      return "a string";
    case Value::TypeArray:
      return "a list";
    case Value::TypeStruct:
      return "a dictionary";
    default:
      return "an unsupported value";
  }
}

}  // namespace cemsac::common
