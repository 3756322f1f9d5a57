// A tiny test harness: each test is a method run by Run(name, body), printing "ok: name" or
// "FAILED: name: why"; Assert throws TestFailure with the reason.
using System;
using System.Diagnostics;

namespace Solstice.Tests
{
    internal sealed class TestFailure : Exception
    {
        public TestFailure(string message) : base(message) { }
    }

    internal static class Assert
    {
        public static void True(bool condition, string why)
        {
            if (!condition) throw new TestFailure(why);
        }

        public static void Equal<T>(T expected, T actual, string what)
        {
            if (!Equals(expected, actual)) throw new TestFailure(what + ": expected " + expected + ", got " + actual);
        }

        public static void Finite(double value, string what)
        {
            if (double.IsNaN(value) || double.IsInfinity(value)) throw new TestFailure(what + " is " + value);
        }

        /// <summary>|actual - expected| ≤ tolerance.</summary>
        public static void Near(double expected, double actual, double tolerance, string what)
        {
            Finite(actual, what);
            if (Math.Abs(actual - expected) > tolerance)
                throw new TestFailure(what + ": expected " + expected + " ± " + tolerance + ", got " + actual);
        }

        public static void Contains(string haystack, string needle, string what)
        {
            if (haystack == null || haystack.IndexOf(needle, StringComparison.Ordinal) < 0)
                throw new TestFailure(what + ": '" + haystack + "' lacks '" + needle + "'");
        }

        /// <summary>Runs <paramref name="body"/> and returns the exception of type T it throws.</summary>
        public static T Throws<T>(Action body, string what) where T : Exception
        {
            try
            {
                body();
            }
            catch (T e)
            {
                return e;
            }
            catch (Exception e)
            {
                throw new TestFailure(what + ": expected " + typeof(T).Name + ", got " + e.GetType().Name + ": " + e.Message);
            }
            throw new TestFailure(what + ": expected " + typeof(T).Name + ", nothing was thrown");
        }

        /// <summary>A SolsticeException with <paramref name="status"/> whose message names <paramref name="fragment"/>.</summary>
        public static SolsticeException Fails(Status status, string fragment, Action body, string what)
        {
            var e = Throws<SolsticeException>(body, what);
            Equal(status, e.Status, what + " status (" + e.Message + ")");
            Contains(e.Message, fragment, what + " message");
            return e;
        }
    }

    internal sealed class Runner
    {
        public int Passed, Failed;

        public void Run(string name, Action body)
        {
            var clock = Stopwatch.StartNew();
            try
            {
                body();
                Passed++;
                Console.WriteLine("ok: " + name + " (" + clock.ElapsedMilliseconds + " ms)");
            }
            catch (Exception e)
            {
                Failed++;
                string why = e is TestFailure ? e.Message : e.GetType().Name + ": " + e.Message + "\n" + e.StackTrace;
                Console.WriteLine("FAILED: " + name + ": " + why);
            }
        }
    }
}
