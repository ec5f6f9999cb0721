"""PySPH's own Poiseuille example (pysph/examples/poiseuille.py, TVF scheme of
Adami, Hu & Adams 2013) at the resolution and box of Liu & Chang 2010's channel.

The example has no option for its resolution or box length: they are the module
constants dx = 1/60 (60 fluid rows across the gap Ly = 1) and Lx = 0.4 Ly. This
wrapper changes only those, to dx = Ly/40 and Lx = Ly/2 (20 x 40 fluid
particles, as in the paper), and runs the example's class unchanged otherwise
(its equations, kernel, integrator, walls, c0 = 10 Vmax, dt rule). Everything
else is the example's command line, e.g.

    python pysph_paper_channel.py --re 0.025 --tf 3000 --pfreq 1280 -d OUT

Its post_process (matplotlib plots) is not called.
"""
import pysph.examples.poiseuille as ex

NY = 40  # fluid rows across the gap, as in the paper (l / dx = 40)

# The example reads these module globals when it builds its particles, its
# scheme (h0) and its time step (h0).
ex.dx = 1.0 / NY
ex.hdx = 1.0
ex.h0 = ex.hdx * ex.dx
ex.ghost_extent = 5 * ex.dx


class PaperChannel(ex.PoiseuilleFlow):
    def initialize(self):
        super().initialize()
        self.Lx = 0.5 * self.Ly  # paper: 5e-4 m periodic length for a 1e-3 m gap


if __name__ == '__main__':
    app = PaperChannel(fname='poiseuille')
    app.run()
