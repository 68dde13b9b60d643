#include "minlp/tree_certificate.hpp"

#include <cmath>

#include "base/infinity.hpp"
#include "base/known_keys.hpp"
#include "solve/result.hpp"

namespace multigoal {

namespace {

using json = nlohmann::json;

double number_at(const json& j, const char* key, double if_null, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + key + ": missing");
  const json& v = j.at(key);
  if (v.is_null()) return if_null;
  if (!v.is_number()) throw InputError(where + key + ": not a number");
  return v.get<double>();
}

std::vector<int> ids_at(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j.at(key).is_array()) throw InputError(where + key + ": missing or not a list of ids");
  std::vector<int> ids;
  for (const json& v : j.at(key)) {
    if (!v.is_number_integer()) throw InputError(where + key + ": not a list of ids");
    ids.push_back(v.get<int>());
  }
  return ids;
}

}  // namespace

json certificate_to_json(const TreeCertificate& c) {
  json enumerations = json::array();
  for (const CertificateEnumeration& e : c.enumerations) {
    json orders = json::array();
    for (const auto& [order, energy] : e.orders) orders.push_back({{"order", order}, {"energy", finite_or_null(energy)}});
    enumerations.push_back({{"prefix", e.prefix}, {"subset", e.subset}, {"orders", orders}});
  }
  json nodes = json::array();
  for (const CertificateNode& n : c.nodes) {
    json node = {{"prefix", n.prefix}, {"closed", n.closed}, {"bound", finite_or_null(n.bound)}};
    if (n.enumeration >= 0) node["enumeration"] = n.enumeration;
    if (n.first >= 0) node["first"] = n.first;
    if (n.restricted) node["restricted"] = true;
    nodes.push_back(std::move(node));
  }
  json j = {{"certificate", "multigoal branch-and-bound"},
            {"instance", instance_to_json(c.instance)},
            {"instance_fingerprint", instance_fingerprint(c.instance)},
            {"segments", c.segments},
            {"min_phase_duration", c.min_phase_duration},
            {"mesh_tolerance", c.mesh_tolerance},
            {"prune_tolerance", c.prune_tolerance},
            {"energy_tolerance", c.energy_tolerance},
            {"subtrees", c.subtrees},
            {"incumbent", {{"order", c.incumbent_order}, {"energy", finite_or_null(c.incumbent_energy)}}},
            {"lower_bound", finite_or_null(c.lower_bound)},
            {"enumerations", enumerations},
            {"nodes", nodes}};
  if (c.restriction) j["restriction"] = certificate_to_json(*c.restriction);
  return j;
}

namespace {

// `at` names where the certificate is in its file, for the errors: the file's own, or
// the restricted tree's nested in it.
TreeCertificate parse_certificate(const json& j, const std::string& at) {
  if (!j.is_object() || j.value("certificate", "") != "multigoal branch-and-bound")
    throw InputError(at == "certificate: " ? "not a certificate (its \"certificate\" is not \"multigoal branch-and-bound\")"
                                            : at + "not a certificate");
  reject_unknown_keys(j,
                      {"certificate", "instance", "instance_fingerprint", "segments", "min_phase_duration",
                       "mesh_tolerance", "prune_tolerance", "energy_tolerance", "subtrees", "incumbent", "lower_bound",
                       "enumerations", "nodes", "restriction"},
                      at);
  TreeCertificate c;
  if (!j.contains("instance")) throw InputError(at + "instance: missing");
  try {
    c.instance = instance_from_json(j.at("instance"));
  } catch (const InputError& e) {
    throw InputError(at + "instance: " + e.what());
  }
  if (j.contains("instance_fingerprint") && j["instance_fingerprint"] != instance_fingerprint(c.instance))
    throw InputError(at + "instance_fingerprint does not match its instance (the instance was edited)");
  const double segments = number_at(j, "segments", -1, at);
  if (segments < 1 || segments != std::floor(segments)) throw InputError(at + "segments: not a positive integer");
  c.segments = static_cast<int>(segments);
  c.min_phase_duration = number_at(j, "min_phase_duration", -1, at);
  c.mesh_tolerance = number_at(j, "mesh_tolerance", -1, at);
  c.prune_tolerance = number_at(j, "prune_tolerance", -1, at);
  c.energy_tolerance = number_at(j, "energy_tolerance", -1, at);
  for (auto [name, v] : {std::pair{"min_phase_duration", c.min_phase_duration}, {"mesh_tolerance", c.mesh_tolerance},
                         {"prune_tolerance", c.prune_tolerance}, {"energy_tolerance", c.energy_tolerance}})
    if (!(v >= 0 && v < 1)) throw InputError(at + name + ": must be in [0, 1)");
  if (j.contains("subtrees")) {  // absent in certificates written before parts existed: the whole tree
    if (!j["subtrees"].is_array()) throw InputError(at + "subtrees: not a list of prefixes");
    for (std::size_t i = 0; i < j["subtrees"].size(); ++i) {
      const json item = {{"prefix", j["subtrees"][i]}};
      c.subtrees.push_back(ids_at(item, "prefix", at + "subtrees[" + std::to_string(i) + "]: "));
    }
  }
  if (!j.contains("incumbent") || !j["incumbent"].is_object()) throw InputError(at + "incumbent: missing");
  reject_unknown_keys(j["incumbent"], {"order", "energy"}, at + "incumbent: ");
  c.incumbent_order = ids_at(j["incumbent"], "order", at + "incumbent: ");
  c.incumbent_energy = number_at(j["incumbent"], "energy", kInf, at + "incumbent: ");
  c.lower_bound = number_at(j, "lower_bound", -kInf, at);

  if (!j.contains("enumerations") || !j["enumerations"].is_array()) throw InputError(at + "enumerations: missing");
  for (std::size_t i = 0; i < j["enumerations"].size(); ++i) {
    const json& e = j["enumerations"][i];
    const std::string where = at + "enumerations[" + std::to_string(i) + "]: ";
    if (!e.is_object()) throw InputError(where + "not an object");
    reject_unknown_keys(e, {"prefix", "subset", "orders"}, where);
    CertificateEnumeration en;
    en.prefix = ids_at(e, "prefix", where);
    en.subset = ids_at(e, "subset", where);
    if (!e.contains("orders") || !e["orders"].is_array()) throw InputError(where + "orders: missing");
    for (const json& o : e["orders"]) {
      if (!o.is_object()) throw InputError(where + "orders: not a list of {order, energy}");
      reject_unknown_keys(o, {"order", "energy"}, where + "orders: ");
      en.orders.emplace_back(ids_at(o, "order", where + "orders: "), number_at(o, "energy", kInf, where + "orders: "));
    }
    c.enumerations.push_back(std::move(en));
  }
  if (!j.contains("nodes") || !j["nodes"].is_array()) throw InputError(at + "nodes: missing");
  for (std::size_t i = 0; i < j["nodes"].size(); ++i) {
    const json& n = j["nodes"][i];
    const std::string where = at + "nodes[" + std::to_string(i) + "]: ";
    if (!n.is_object()) throw InputError(where + "not an object");
    reject_unknown_keys(n, {"prefix", "closed", "bound", "enumeration", "first", "restricted"}, where);
    CertificateNode node;
    node.prefix = ids_at(n, "prefix", where);
    if (!n.contains("closed") || !n["closed"].is_boolean()) throw InputError(where + "closed: missing or not true/false");
    node.closed = n["closed"].get<bool>();
    node.bound = number_at(n, "bound", node.closed ? kInf : -kInf, where);
    if (n.contains("enumeration")) {
      if (!n["enumeration"].is_number_integer()) throw InputError(where + "enumeration: not an index");
      node.enumeration = n["enumeration"].get<int>();
      if (node.enumeration < 0 || node.enumeration >= static_cast<int>(c.enumerations.size()))
        throw InputError(where + "enumeration: " + std::to_string(node.enumeration) + " is not an enumeration's index");
    }
    if (n.contains("first")) {
      if (!n["first"].is_number_integer()) throw InputError(where + "first: not a waypoint id");
      node.first = n["first"].get<int>();
    }
    if (n.contains("restricted")) {
      if (!n["restricted"].is_boolean()) throw InputError(where + "restricted: not true/false");
      node.restricted = n["restricted"].get<bool>();
      if (node.restricted && (node.enumeration >= 0 || node.first >= 0))
        throw InputError(where + "restricted, and an enumeration too: a bound rests on one of the two");
    }
    c.nodes.push_back(std::move(node));
  }
  if (j.contains("restriction"))
    c.restriction = std::make_shared<TreeCertificate>(parse_certificate(j["restriction"], at + "restriction: "));
  return c;
}

}  // namespace

TreeCertificate certificate_from_json(const json& j) { return parse_certificate(j, "certificate: "); }

TreeCertificate load_certificate(const std::string& path) {
  const json j = read_json_file(path, "certificate");
  try {
    return certificate_from_json(j);
  } catch (const InputError& e) {
    throw InputError("'" + path + "': " + e.what());
  }
}

}  // namespace multigoal
