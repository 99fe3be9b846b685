// The reference workload in Enki (Debian libenki-dev), through its C++ API. Built and run by
// benchmarks/run.py: reads the obstacles and the robots' start poses (metres, radians) on stdin,
// steps the world, prints {"wall_s": …} of the stepping loop only.
//
// Enki works in centimetres. Robots are DifferentialWheeled of radius 20 cm with 8 IRSensors
// evenly round the body (Enki's IR sensor casts 3 rays over ±15°, always), range 300 cm;
// obstacles are static cylinders and boxes (mass < 0). The rule is the workload's: forward speed
// scaled by the nearest front reading, turn by left − right.
#include <enki/PhysicalEngine.h>
#include <enki/interactions/IRSensor.h>
#include <enki/robots/DifferentialWheeled.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace Enki;

struct Bot : public DifferentialWheeled {
    std::vector<IRSensor*> ir;
    Bot() : DifferentialWheeled(33.0, 130.0, 0.0) {
        setCylindric(20.0, 10.0, 1000.0);
        for (int k = 0; k < 8; ++k) {
            double a = k * 2.0 * M_PI / 8.0;
            ir.push_back(new IRSensor(this, Vector(20.0 * std::cos(a), 20.0 * std::sin(a)), 5.0, a, 300.0, 3731, 0.3, 0.7, 0.0));
            addLocalInteraction(ir.back());
        }
    }
    ~Bot() override {
        for (auto* s : ir) delete s;
    }
    void decide() {
        auto d = [this](int k) { return std::min(ir[k]->getDist(), 300.0); };
        double front = std::min({d(0), d(1), d(7)});
        double u = 104.0 * std::clamp(front / 300.0, 0.0, 1.0);          // cm/s
        double w = 4.8 * std::clamp((d(2) - d(6)) / 300.0, -1.0, 1.0);     // rad/s
        leftSpeed = u - w * 33.0 / 2.0;
        rightSpeed = u + w * 33.0 / 2.0;
    }
};

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: enki_harness STEPS < workload\n");
        return 2;
    }
    int steps = std::stoi(argv[1]);
    World world(2000.0, 2000.0);  // the arena [-10, 10]² m, shifted by +10 m
    std::vector<Bot*> bots;
    std::string kind;
    double x, y, c;
    while (std::cin >> kind >> x >> y >> c) {
        if (kind == "circle") {
            auto* o = new PhysicalObject;
            o->setCylindric(c * 100.0, 10.0, -1.0);
            o->pos = Point((x + 10.0) * 100.0, (y + 10.0) * 100.0);
            world.addObject(o);
        } else if (kind == "box") {
            auto* o = new PhysicalObject;
            o->setRectangular(60.0, 60.0, 10.0, -1.0);
            o->pos = Point((x + 10.0) * 100.0, (y + 10.0) * 100.0);
            o->angle = c;
            world.addObject(o);
        } else if (kind == "robot") {
            auto* b = new Bot;
            b->pos = Point((x + 10.0) * 100.0, (y + 10.0) * 100.0);
            b->angle = c;
            world.addObject(b);
            bots.push_back(b);
        }
    }
    auto start = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) {
        for (auto* b : bots) b->decide();
        world.step(0.05);
    }
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("{\"wall_s\": %.9f, \"robots\": %zu}\n", wall, bots.size());
    return 0;
}
