// VAMP's RRT-Connect on MotionBenchMaker problems, for bench/vamp_mbm/compare.py.
//
// Reads the plain-text problem list that compare.py writes (one problem per block:
// P set index valid problem / S start / G goal... / C cylinder... / B box... / Z sphere... / E)
// and prints per valid problem: set index solved milliseconds iterations.
// Settings follow VAMP's own MotionBenchMaker script for Fetch: RRT-Connect, range 1.0,
// Halton sampler reset per problem, cylinders as capsules (as boxes in the `box` set).
#include <vamp/collision/factory.hh>
#include <vamp/planning/rrtc.hh>
#include <vamp/planning/validate.hh>
#include <vamp/random/halton.hh>
#include <vamp/robots/fetch.hh>

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using Robot = vamp::robots::Fetch;
static constexpr std::size_t rake = vamp::FloatVectorWidth;
using EnvironmentInput = vamp::collision::Environment<float>;
using EnvironmentVector = vamp::collision::Environment<vamp::FloatVector<rake>>;
using RRTC = vamp::planning::RRTC<Robot, rake, Robot::resolution>;

namespace factory = vamp::collision::factory;

static void add_cuboid(EnvironmentInput &env, const vamp::collision::Cuboid<float> &c)
{
    if (c.axis_3_z == 1.)
        env.z_aligned_cuboids.push_back(c);
    else
        env.cuboids.push_back(c);
}

int main(int argc, char **argv)
{
    if (argc != 2)
    {
        std::cerr << "usage: vamp_mbm PROBLEMS.txt\n";
        return 2;
    }
    std::ifstream file(argv[1]);
    if (!file)
    {
        std::cerr << "cannot read " << argv[1] << "\n";
        return 2;
    }
    auto rng = std::make_shared<vamp::rng::Halton<Robot>>();
    vamp::planning::RRTCSettings settings;
    settings.range = 1.0;
    settings.max_iterations = 1000000;
    settings.max_samples = 1000000;

    std::string line, set, problem;
    int index = 0, valid = 0;
    Robot::ConfigurationArray start{};
    std::vector<Robot::Configuration> goals;
    EnvironmentInput env;
    while (std::getline(file, line))
    {
        std::istringstream in(line);
        char kind;
        in >> kind;
        auto read = [&](int n)
        {
            std::vector<float> v(n);
            for (auto &x : v)
                in >> x;
            return v;
        };
        if (kind == 'P')
        {
            in >> set >> index >> valid >> problem;
            goals.clear();
            env = EnvironmentInput();
        }
        else if (kind == 'S')
        {
            auto v = read(Robot::dimension);
            std::copy(v.begin(), v.end(), start.begin());
        }
        else if (kind == 'G')
        {
            auto v = read(Robot::dimension);
            Robot::ConfigurationArray goal{};
            std::copy(v.begin(), v.end(), goal.begin());
            goals.emplace_back(goal);
        }
        else if (kind == 'C')
        {
            auto v = read(8);  // position, euler xyz, radius, length
            std::array<float, 3> c{v[0], v[1], v[2]}, e{v[3], v[4], v[5]};
            if (problem == "box")
            {
                std::array<float, 3> half{v[6], v[6], v[7] / 2};
                add_cuboid(env, factory::cuboid::array(c, e, half));
            }
            else
            {
                auto capsule = factory::cylinder::center::array(c, e, v[6], v[7]);
                if (capsule.xv == 0. and capsule.yv == 0.)
                    env.z_aligned_capsules.push_back(capsule);
                else
                    env.capsules.push_back(capsule);
            }
        }
        else if (kind == 'B')
        {
            auto v = read(9);  // position, euler xyz, half extents
            add_cuboid(env, factory::cuboid::array({v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}));
        }
        else if (kind == 'Z')
        {
            auto v = read(4);
            env.spheres.push_back(factory::sphere::array({v[0], v[1], v[2]}, v[3]));
        }
        else if (kind == 'E' and valid)
        {
            env.sort();
            EnvironmentVector environment(env);
            rng->reset();
            auto result = RRTC::solve(Robot::Configuration(start), goals, environment, settings, rng);
            std::cout << set << " " << index << " " << (result.path.empty() ? 0 : 1) << " "
                      << result.nanoseconds / 1e6 << " " << result.iterations << "\n";
        }
    }
    return 0;
}
