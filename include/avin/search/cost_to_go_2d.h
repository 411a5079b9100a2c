#pragma once
// The exact 2D cost-to-go of one goal cell on an 8-connected graph given by per-cell move masks, computed
// as far as it is asked for ("reverse resumable A*", D. Silver, Cooperative Pathfinding, AIIDE 2005).
//
// A backward search from the goal runs only until the cell asked for is closed; the next request resumes
// it. Ordered by g + octile distance to a focus cell (the query's start), it closes the cells between
// goal and start first, which is where a forward search asks. The octile distance is consistent on
// these graphs, so every closed cell has its exact cost-to-go, whatever the focus; run to exhaustion
// (complete()) it is the whole Dijkstra field. A lattice query then pays for the cells its search
// touches, not for the map's area.
//
// The move masks must be symmetric (move a from c valid exactly when move a ^ 4 from its target is):
// the backward search walks the forward moves. Costs: 1 straight, sqrt(2) diagonal (cells).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace avin::search
{
    class ResumableCostToGo2D
    {
    public:
        /** @p moveMasks: width x height bytes (row-major, bit a = move a of MOVE_DX/MOVE_DY valid), kept
         *  by pointer: it must outlive this object. @p focusX/@p focusY: the cell to search towards (-1:
         *  none, Dijkstra order). @p stop is polled every FIELD_CHECK_INTERVAL expansions; once it
         *  fires, stopped() is true and every cell not yet closed reads 0 (admissible). */
        ResumableCostToGo2D(int width, int height, const std::uint8_t *moveMasks, int goalX, int goalY,
                            int focusX = -1, int focusY = -1, std::function<bool()> stop = {});

        /** Exact cost-to-go of @p cell (INFINITE_COST when unreachable), searching further if needed. */
        double at(int cell)
        {
            const double v = final_[static_cast<std::size_t>(cell)];
            return v >= 0.0 ? v : resolve(cell);
        }
        /** Runs the search to exhaustion (or until stopped): then values() is the whole field (0 where
         *  a stopped search did not get to). */
        void complete();
        /** Per cell: the cost-to-go where known, INFINITE_COST where unreachable (after complete()),
         *  a negative number where not yet searched. */
        const std::vector<double> &values() const
        {
            return final_;
        }
        bool stopped() const
        {
            return stopped_;
        }
        /** Cells closed so far (the search's work). */
        std::size_t expansions() const
        {
            return expansions_;
        }

    private:
        struct Entry
        {
            double f, g;
            int cell;
        };
        double resolve(int cell);
        /** Closes the next cell; false when the search is exhausted or stopped. */
        bool step();
        void push(int cell, double g);

        int width_;
        const std::uint8_t *masks_;
        int focusX_, focusY_;
        std::function<bool()> stop_;
        std::vector<double> final_;  ///< closed: the exact value; else -1 (INFINITE_COST once exhausted)
        std::vector<double> g_;      ///< tentative values of open cells
        std::vector<Entry> heap_;    ///< binary min-heap on (f, higher g first, cell)
        std::size_t expansions_{0};
        std::size_t sinceCheck_{0};
        bool exhausted_{false};
        bool stopped_{false};
    };
}  // namespace avin::search
