#pragma once
// One exception family for the whole library. Messages name the input (file, line, field) and
// what is wrong with it, so a user can fix the input without reading our code.
#include <stdexcept>
#include <string>

namespace avin
{
    /** Base of every exception this library throws. */
    class Error : public std::runtime_error
    {
    public:
        using std::runtime_error::runtime_error;
    };

    /** Malformed, truncated, oversized or otherwise invalid user input (maps, configs, datasets...). */
    class InputError : public Error
    {
    public:
        /** @param source file name or other input name; @param where line/field ("" if none). */
        InputError(const std::string &source, const std::string &where, const std::string &what)
          : Error(source + (where.empty() ? "" : ":" + where) + ": " + what)
        {
        }
        explicit InputError(const std::string &message) : Error(message)
        {
        }
    };

    /** A query that cannot be answered as posed: start/goal out of bounds or in collision. */
    class QueryError : public Error
    {
    public:
        using Error::Error;
    };
}  // namespace avin
