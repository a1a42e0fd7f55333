// python/src/perception.cpp — strata.Perceiver: image -> detections -> weighted atoms
// (strata/perception/perception.hpp). Images are numpy uint8 arrays, wrapped as a cv::Mat over
// the array's own buffer (no copy).
#include <cmath>
#include <memory>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "perceived.hpp"
#include "strata/perception/perception.hpp"

namespace strata::python {

namespace {

using namespace strata::perception;

std::string type_name(const py::handle& o) { return py::str(py::type::of(o).attr("__name__")).cast<std::string>(); }

// A cv::Mat header over the array's pixels: H x W (grey), H x W x 1 or H x W x 3 (BGR), uint8,
// each row's pixels contiguous (rows may be padded: a crop of a larger frame is taken as is).
cv::Mat image_arg(const py::handle& obj) {
  if (!py::isinstance<py::array>(obj))
    throw py::type_error("image must be a numpy.ndarray (H x W x 3 BGR or H x W grey, dtype uint8), not " +
                         type_name(obj));
  py::array a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().equal(py::dtype::of<uint8_t>()))  // (equal, not the same object: dtypes need not be singletons)
    throw py::type_error("image must have dtype uint8, not " + py::str(a.dtype()).cast<std::string>() +
                         " (convert with image.astype(numpy.uint8) after scaling to 0..255)");
  const py::ssize_t nd = a.ndim();
  if (nd != 2 && nd != 3)
    throw py::value_error("image must be H x W (grey) or H x W x 3 (BGR), not an array of " + std::to_string(nd) +
                          " dimensions");
  const py::ssize_t h = a.shape(0), w = a.shape(1), c = nd == 3 ? a.shape(2) : 1;
  if (c != 1 && c != 3)
    throw py::value_error("image must have 1 (grey) or 3 (BGR) channels, not " + std::to_string(c) +
                          (c == 4 ? " (BGRA: drop alpha with image[:, :, :3] or cv2.cvtColor(image, cv2.COLOR_BGRA2BGR))" : ""));
  if (h < 1 || w < 1) throw py::value_error("image is empty (" + std::to_string(h) + " x " + std::to_string(w) + ")");
  if (h > (1 << 20) || w > (1 << 20) || h * w > (py::ssize_t(1) << 30))
    throw py::value_error("image is too large (" + std::to_string(h) + " x " + std::to_string(w) + ")");
  const py::ssize_t s0 = a.strides(0), s1 = a.strides(1), s2 = nd == 3 ? a.strides(2) : 1;
  if ((c > 1 && s2 != 1) || s1 != c || s0 < w * c)  // (a single channel's stride does not matter)
    throw py::value_error("image pixels must be contiguous within each row (C order); make a contiguous copy with "
                          "numpy.ascontiguousarray(image)");
  return cv::Mat(int(h), int(w), c == 3 ? CV_8UC3 : CV_8UC1, const_cast<void*>(a.data()), size_t(s0));
}

std::array<std::array<double, 2>, 4> corners_arg(const py::handle& c) {
  std::array<std::array<double, 2>, 4> out{};
  py::sequence s;
  if (py::isinstance<py::array>(c)) s = c.attr("tolist")();
  else s = py::reinterpret_borrow<py::sequence>(c);
  if (!py::isinstance<py::sequence>(s) || py::len(s) != 4) throw py::value_error("a detection's corners must be 4 (x, y) points");
  for (size_t i = 0; i < 4; ++i) {
    py::sequence p = s[i];
    if (py::len(p) != 2) throw py::value_error("a detection's corners must be 4 (x, y) points");
    out[i] = {p[0].cast<double>(), p[1].cast<double>()};
    if (!std::isfinite(out[i][0]) || !std::isfinite(out[i][1])) throw py::value_error("a corner is not finite");
  }
  return out;
}

// A detection made elsewhere: {"id", "corners", optional "hamming", "margin"}. Center, size and
// homography come from the corners (apriltag's order); located later by perceive_detections.
Detection detection_arg(const py::handle& h) {
  if (!py::isinstance<py::dict>(h))
    throw py::type_error("a detection must be a dict {'id': int, 'corners': [(x, y)] * 4, 'hamming': int, 'margin': float}");
  py::dict d = py::reinterpret_borrow<py::dict>(h);
  if (!d.contains("id") || !d.contains("corners")) throw py::value_error("a detection needs 'id' and 'corners'");
  Detection det;
  det.id = d["id"].cast<int>();
  det.corners = corners_arg(d["corners"]);
  det.hamming = d.contains("hamming") ? d["hamming"].cast<int>() : 0;
  det.margin = d.contains("margin") ? d["margin"].cast<double>() : 100.0;
  det.H = homography_from_corners(det.corners);
  det.center = {det.H[2] / det.H[8], det.H[5] / det.H[8]};
  double area = 0;
  for (size_t i = 0; i < 4; ++i) {
    const auto& p = det.corners[i];
    const auto& q = det.corners[(i + 1) % 4];
    area += p[0] * q[1] - q[0] * p[1];
  }
  det.size_px = std::sqrt(std::abs(area) / 2);
  det.located = false;
  return det;
}

}  // namespace

std::string default_data_dir_text() { return strata::world::default_data_dir(); }

void bind_perception(py::module_& m) {
  m.def("default_data_dir", &default_data_dir_text,
        "The data folder (holding block_assembly/) used when none is given: $STRATA_DATA, else the installed "
        "or the source tree's datasets/.");
  py::class_<Perceived, std::shared_ptr<Perceived>>(m, "Perceived",
      "What Perceiver.perceive saw: detections, site observations and the weighted atoms (the grounding) "
      "that Session.plan takes.")
      .def_property_readonly("detections", &Perceived::detections,
                             "One dict per detection of a catalogue id: id, block, hamming, margin, p_correct, site "
                             "(None off the grid), level ('z1'..., None off the grid), corners (4 (x, y) image points), "
                             "center, attributes ({attribute: {label: p}}).")
      .def_property_readonly("sites", &Perceived::sites, "Obstacle markers: dicts {site, seen, p_blocked}.")
      .def_property_readonly("atoms", &Perceived::atoms, "The independent weighted atoms: {atom: p}.")
      .def_property_readonly("groups", &Perceived::groups,
                             "The annotated disjunctions: dicts {name, atoms: {atom: p}, condition}.")
      .def("to_problog", [](const Perceived& p) { return to_problog(p.scene.grounding); },
           "The grounding as a ProbLog fragment (one fact or annotated disjunction per line).")
      .def("to_json", [](const Perceived& p) { return to_json(p.scene.grounding); },
           "The grounding as JSON text ([{atom, p}, {atom, p, group}, ...]).")
      .def("__repr__", [](const Perceived& p) {
        return "<strata.Perceived " + std::to_string(p.scene.blocks.size()) + " detections, " +
               std::to_string(p.scene.grounding.atoms.size()) + " atoms, " +
               std::to_string(p.scene.grounding.groups.size()) + " groups>";
      });

  py::class_<Perceiver, std::shared_ptr<Perceiver>>(m, "Perceiver",
      "The perception chain: AprilTag detection, attribute classification, calibration, grounding.\n\n"
      "Perceiver(data_dir=None, calibration=None, *, population='spares', task=None)\n\n"
      "data_dir holds block_assembly/{catalogue,world,calibration}.json (default: $STRATA_DATA, the installed\n"
      "or the source tree's datasets/); calibration replaces the default calibration file; population:\n"
      "'spares' or 'plain', the scenes the calibration is for; task: a task folder (such as\n"
      "datasets/bin_sorting) holding world.json, catalogue.json and calibration.json, instead of data_dir;\n"
      "its task.json names the atoms' predicates (facts.object, facts.blocked).\n"
      "A Perceiver is thread-safe: perceive releases\n"
      "the GIL, so threads perceiving frames run in parallel.")
      .def(py::init([](py::object data_dir, py::object calibration, const std::string& population, py::object task) {
             std::string c = calibration.is_none() ? "" : path_arg(calibration, "calibration");
             PerceiveOptions o;
             try {
               o.population = parse_population(population);
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
             if (!task.is_none()) {
               if (!data_dir.is_none()) throw py::value_error("give task or data_dir, not both");
               const std::string t = path_arg(task, "task");
               py::gil_scoped_release nogil;
               return std::make_shared<Perceiver>(t, c, o);  // (its task.json names the atoms' predicates)
             }
             std::string d = data_dir.is_none() ? strata::world::default_data_dir() : path_arg(data_dir, "data_dir");
             py::gil_scoped_release nogil;
             return std::make_shared<Perceiver>(d, c, o);
           }),
           py::arg("data_dir") = py::none(), py::arg("calibration") = py::none(), py::kw_only(),
           py::arg("population") = "spares", py::arg("task") = py::none())
      .def("perceive",
           [](const Perceiver& self, py::object image) {
             cv::Mat img = image_arg(image);  // a view of the array's buffer; `image` keeps it alive
             auto out = std::make_shared<Perceived>();
             {
               py::gil_scoped_release nogil;
               out->scene = self.perceive(img, self.world().camera.scaled_to(img.cols, img.rows));
             }
             return out;
           },
           py::arg("image"),
           "Perceives one frame: a numpy uint8 array, H x W x 3 (BGR, as cv2 gives it) or H x W (grey), read in "
           "place (no copy). The world's camera is scaled to the image's size. Returns a Perceived. Raises "
           "TypeError / ValueError for an unusable array.")
      .def("perceive_detections",
           [](const Perceiver& self, py::iterable detections, py::object image) {
             std::vector<Detection> dets;
             for (const py::handle& d : detections) dets.push_back(detection_arg(d));
             cv::Mat img = image.is_none() ? cv::Mat() : image_arg(image);
             Camera cam = img.empty() ? self.world().camera : self.world().camera.scaled_to(img.cols, img.rows);
             auto out = std::make_shared<Perceived>();
             {
               py::gil_scoped_release nogil;
               out->scene = self.perceive_detections(img, cam, std::move(dets));
             }
             return out;
           },
           py::arg("detections"), py::arg("image") = py::none(),
           "From detections made by another detector: dicts {id, corners (4 (x, y) in apriltag's order), hamming, "
           "margin} (hamming 0 and margin 100, a clear detection, when not given: the calibrated p_correct depends "
           "on them). They are located with the world's camera; attributes and obstacle markers are read from "
           "`image` when given (without an image no attributes are classified and every site gets the prior).")
      .def_property_readonly("camera_size", [](const Perceiver& self) {
        return py::make_tuple(self.world().camera.width, self.world().camera.height);
      }, "(width, height) of the world's camera.")
      .def("__repr__", [](const Perceiver& self) {
        return "<strata.Perceiver " + std::to_string(self.catalogue().blocks.size()) + " catalogue blocks, camera " +
               std::to_string(self.world().camera.width) + "x" + std::to_string(self.world().camera.height) + ">";
      });
}

}  // namespace strata::python

namespace strata::python {

py::list Perceived::detections() const {
  py::list out;
  for (const auto& b : scene.blocks) {
    const auto& d = b.det;
    py::list corners;
    for (const auto& c : d.corners) corners.append(py::make_tuple(c[0], c[1]));
    py::dict attrs;
    for (int a = 0; a < perception::kAttributes; ++a) {
      const auto& dist = b.attrs[size_t(a)];
      if (dist.labels.empty()) continue;
      py::dict lp;
      for (size_t i = 0; i < dist.labels.size() && i < dist.p.size(); ++i) lp[py::str(dist.labels[i])] = dist.p[i];
      attrs[perception::attribute_name(perception::Attribute(a))] = lp;
    }
    out.append(fields("id", d.id, "block", "b" + std::to_string(d.id), "hamming", d.hamming, "margin", d.margin,
                      "p_correct", b.p_correct, "site", d.site.empty() ? py::object(py::none()) : py::str(d.site),
                      "level", d.level ? py::object(py::str("z" + std::to_string(d.level))) : py::none(), "corners",
                      corners, "center", py::make_tuple(d.center[0], d.center[1]), "attributes", attrs));
  }
  return out;
}

py::list Perceived::sites() const {
  py::list out;
  for (const auto& s : scene.sites) out.append(fields("site", s.site, "seen", s.seen, "p_blocked", s.p_blocked));
  return out;
}

py::dict Perceived::atoms() const { return by_atom(scene.grounding.atoms); }

py::list Perceived::groups() const {
  py::list out;
  for (const auto& g : scene.grounding.groups)
    out.append(fields("name", g.name, "atoms", by_atom(g.atoms), "condition", g.condition));
  return out;
}

}  // namespace strata::python
