#include "avin/search/cost_to_go_2d.h"

#include <algorithm>
#include <cmath>

#include "avin/search/astar.h"
#include "avin/search/grid2d.h"

namespace avin::search
{
    namespace
    {
        /** Heap order: lower f first, then higher g (deeper), then lower cell: a strict total order, so
         *  the order of expansions does not depend on the heap. std::*_heap keep the "largest" on top. */
        struct Later
        {
            template <class E>
            bool operator()(const E &a, const E &b) const
            {
                if (a.f != b.f)
                    return a.f > b.f;
                if (a.g != b.g)
                    return a.g < b.g;
                return a.cell > b.cell;
            }
        };
    }  // namespace

    ResumableCostToGo2D::ResumableCostToGo2D(int width, int height, const std::uint8_t *moveMasks, int goalX,
                                             int goalY, int focusX, int focusY, std::function<bool()> stop)
      : width_(width),
        masks_(moveMasks),
        focusX_(focusX),
        focusY_(focusY),
        stop_(std::move(stop))
    {
        const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
        final_.assign(n, -1.0);
        g_.assign(n, INFINITE_COST);
        if (goalX < 0 || goalY < 0 || goalX >= width || goalY >= height)
        {
            exhausted_ = true;
            std::fill(final_.begin(), final_.end(), INFINITE_COST);
            return;
        }
        push(goalY * width + goalX, 0.0);
    }

    void ResumableCostToGo2D::push(int cell, double g)
    {
        g_[static_cast<std::size_t>(cell)] = g;
        double h = 0.0;
        if (focusX_ >= 0)
            h = octileDistance(cell % width_ - focusX_, cell / width_ - focusY_);
        // f rounded to 1e-9 for the order only (as AStar's keys): equal-f cells then really tie and
        // the deeper one goes first, instead of whichever the rounding of the sums favoured.
        heap_.push_back({std::round((g + h) * 1e9) * 1e-9, g, cell});
        std::push_heap(heap_.begin(), heap_.end(), Later{});
    }

    bool ResumableCostToGo2D::step()
    {
        while (!heap_.empty())
        {
            std::pop_heap(heap_.begin(), heap_.end(), Later{});
            const Entry e = heap_.back();
            heap_.pop_back();
            const auto c = static_cast<std::size_t>(e.cell);
            if (final_[c] >= 0.0 || e.g != g_[c])
                continue;  // closed already, or a stale entry of an improved cell
            if (stop_ && ++sinceCheck_ >= FIELD_CHECK_INTERVAL)
            {
                sinceCheck_ = 0;
                if (stop_())
                {
                    stopped_ = true;
                    return false;
                }
            }
            final_[c] = e.g;
            ++expansions_;
            // Symmetric masks: the cells that reach c by move a are those c reaches by move a.
            unsigned m = masks_[c];
            while (m != 0)
            {
                const int a = detail::lowestBit(m);
                m &= m - 1;
                const int next = e.cell + MOVE_DY[a] * width_ + MOVE_DX[a];
                const auto nc = static_cast<std::size_t>(next);
                const double g = e.g + moveCost2D(a);
                if (final_[nc] < 0.0 && g < g_[nc])
                    push(next, g);
            }
            return true;
        }
        exhausted_ = true;
        return false;
    }

    double ResumableCostToGo2D::resolve(int cell)
    {
        const auto c = static_cast<std::size_t>(cell);
        while (final_[c] < 0.0)
        {
            if (stopped_)
                return 0.0;
            if (exhausted_ || !step())
            {
                if (stopped_)
                    return 0.0;
                final_[c] = INFINITE_COST;  // exhausted without reaching it: unreachable
            }
        }
        return final_[c];
    }

    void ResumableCostToGo2D::complete()
    {
        while (!exhausted_ && !stopped_)
            step();
        // Exhausted: what was not reached is unreachable. Stopped: it reads 0, as at() answers then.
        const double rest = stopped_ ? 0.0 : INFINITE_COST;
        for (double &v : final_)
            if (v < 0.0)
                v = rest;
    }
}  // namespace avin::search
