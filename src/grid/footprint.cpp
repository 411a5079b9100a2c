#include "avin/grid/footprint.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/input_file.h"

namespace avin::grid
{
    namespace
    {
        constexpr double MAX_FOOTPRINT_EXTENT_M = 100.0;  // anything larger is a units mistake
        constexpr std::size_t MAX_WHEELS = 64;
        constexpr std::uintmax_t MAX_FOOTPRINT_BYTES = 1u << 20;

        /** A scalar's text; a list or mapping where a name belongs is an InputError, not a YAML exception. */
        std::string scalarText(const YAML::Node &node, const std::string &path, const std::string &field)
        {
            if (!node.IsScalar())
                throw InputError(path, field, "expected a plain name, found a list or mapping");
            return node.Scalar();
        }

        double readNumber(const YAML::Node &node, const std::string &path, const std::string &field)
        {
            if (!node)
                throw InputError(path, field, "missing");
            double v = 0.0;
            try
            {
                v = node.as<double>();
            }
            catch (const YAML::Exception &)
            {
                throw InputError(path, field, "is not a number");
            }
            if (!std::isfinite(v))
                throw InputError(path, field, "must be finite");
            return v;
        }
    }  // namespace

    Footprint::Footprint(std::string name, std::vector<WheelBox> wheels) : name_(std::move(name)), wheels_(std::move(wheels))
    {
        if (wheels_.empty())
            throw InputError("footprint '" + name_ + "': no wheels");
    }

    Footprint Footprint::centauro()
    {
        std::vector<WheelBox> w;
        for (auto [x, y] : {std::pair{0.4, 0.4}, {-0.4, 0.4}, {-0.4, -0.4}, {0.4, -0.4}})
            w.push_back(WheelBox{x, y, 0.0, 0.03, 0.03});
        return Footprint("centauro", w);
    }

    Footprint Footprint::loadYaml(const std::string &path)
    {
        YAML::Node root;
        const std::string text = readInputFile(path, "footprint file", MAX_FOOTPRINT_BYTES);
        try
        {
            root = YAML::Load(text);
        }
        catch (const YAML::Exception &e)
        {
            throw InputError(path, "line " + std::to_string(e.mark.line + 1), "YAML error: " + printableText(e.msg));
        }
        if (!root.IsMap())
            throw InputError(path, "", "footprint file must be a YAML mapping with 'wheels'");
        for (const auto &kv : root)
        {
            const std::string key = scalarText(kv.first, path, "key");
            if (key != "name" && key != "wheels")
                throw InputError(path, "", "unknown key " + quotedName(key) + " (expected name, wheels)");
        }
        std::string name = "footprint";
        if (root["name"])
            name = scalarText(root["name"], path, "name");
        const YAML::Node wheels = root["wheels"];
        if (!wheels || !wheels.IsSequence() || wheels.size() == 0)
            throw InputError(path, "wheels", "must be a non-empty list of boxes");
        if (wheels.size() > MAX_WHEELS)
            throw InputError(path, "wheels", "more than " + std::to_string(MAX_WHEELS) + " boxes");
        std::vector<WheelBox> boxes;
        for (std::size_t i = 0; i < wheels.size(); ++i)
        {
            const YAML::Node w = wheels[i];
            const std::string f = "wheels[" + std::to_string(i) + "]";
            if (!w.IsMap())
                throw InputError(path, f, "must be a mapping {x, y, yaw, length, width}");
            for (const auto &kv : w)
            {
                const std::string key = scalarText(kv.first, path, f + " key");
                if (key != "x" && key != "y" && key != "yaw" && key != "length" && key != "width")
                    throw InputError(path, f, "unknown key " + quotedName(key) + " (expected x, y, yaw, length, width)");
            }
            WheelBox b;
            b.x = readNumber(w["x"], path, f + ".x");
            b.y = readNumber(w["y"], path, f + ".y");
            b.yaw = w["yaw"] ? readNumber(w["yaw"], path, f + ".yaw") : 0.0;
            b.length = readNumber(w["length"], path, f + ".length");
            b.width = readNumber(w["width"], path, f + ".width");
            if (b.length <= 0.0 || b.width <= 0.0)
                throw InputError(path, f, "length and width must be > 0");
            if (std::abs(b.x) + b.length > MAX_FOOTPRINT_EXTENT_M || std::abs(b.y) + b.width > MAX_FOOTPRINT_EXTENT_M)
                throw InputError(path, f, "box lies more than 100 m from the base centre (units must be metres)");
            boxes.push_back(b);
        }
        return Footprint(name, boxes);
    }

    void Footprint::saveYaml(const std::string &path) const
    {
        std::ostringstream out;
        out.precision(17);
        out << "name: " << name_ << "\nwheels:\n";
        for (const auto &b : wheels_)
            out << "  - {x: " << b.x << ", y: " << b.y << ", yaw: " << b.yaw << ", length: " << b.length
                << ", width: " << b.width << "}\n";
        writeFileAtomic(path, out.str());
    }

    double Footprint::wheelRadius() const
    {
        double r = 0.0;
        for (const auto &b : wheels_)
            r = std::max(r, std::hypot(b.x, b.y));
        return r;
    }

    double Footprint::reach() const
    {
        double r = 0.0;
        for (const auto &c : corners(0.0, 0.0, 0.0))
            r = std::max(r, std::hypot(c.first, c.second));
        return r;
    }

    std::vector<std::pair<double, double>> Footprint::corners(double x, double y, double theta) const
    {
        std::vector<std::pair<double, double>> out;
        const double c = std::cos(theta), s = std::sin(theta);
        for (const auto &b : wheels_)
        {
            const double bx = x + c * b.x - s * b.y;
            const double by = y + s * b.x + c * b.y;
            const double cy = std::cos(theta + b.yaw), sy = std::sin(theta + b.yaw);
            const double hx = 0.5 * b.length, hy = 0.5 * b.width;
            for (auto [u, v] : {std::pair{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}})
                out.emplace_back(bx + cy * u - sy * v, by + sy * u + cy * v);
        }
        return out;
    }

    bool boxOverlapsCell(double cx, double cy, double hx, double hy, double yaw, int ix, int iy)
    {
        // Separating axes: the cell's x and y axes, and the box's two axes. Touching (zero-width
        // overlap, within 1e-12) counts as separated.
        constexpr double eps = 1e-12;
        const double c = std::cos(yaw), s = std::sin(yaw);
        // Box half-extent projected on world x and y.
        const double ex = std::abs(c) * hx + std::abs(s) * hy;
        const double ey = std::abs(s) * hx + std::abs(c) * hy;
        if (cx + ex <= ix + eps || cx - ex >= ix + 1 - eps)
            return false;
        if (cy + ey <= iy + eps || cy - ey >= iy + 1 - eps)
            return false;
        // Cell centre relative to the box, projected on the box axes; the cell's half extent is 0.5.
        const double rx = ix + 0.5 - cx, ry = iy + 0.5 - cy;
        const double pu = c * rx + s * ry;
        const double pv = -s * rx + c * ry;
        const double cu = 0.5 * (std::abs(c) + std::abs(s));
        if (std::abs(pu) >= hx + cu - eps)
            return false;
        if (std::abs(pv) >= hy + cu - eps)
            return false;
        return true;
    }

    std::vector<CellOffset> Footprint::coveredCells(double cx, double cy, double theta, double resolution) const
    {
        std::vector<CellOffset> cells;
        const double c = std::cos(theta), s = std::sin(theta);
        for (const auto &b : wheels_)
        {
            const double bx = cx + (c * b.x - s * b.y) / resolution;
            const double by = cy + (s * b.x + c * b.y) / resolution;
            const double hx = 0.5 * b.length / resolution, hy = 0.5 * b.width / resolution;
            const double r = std::hypot(hx, hy);
            for (int iy = static_cast<int>(std::floor(by - r)); iy <= static_cast<int>(std::floor(by + r)); ++iy)
                for (int ix = static_cast<int>(std::floor(bx - r)); ix <= static_cast<int>(std::floor(bx + r)); ++ix)
                    if (boxOverlapsCell(bx, by, hx, hy, theta + b.yaw, ix, iy))
                        cells.push_back({ix, iy});
        }
        std::sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
        return cells;
    }
}  // namespace avin::grid
