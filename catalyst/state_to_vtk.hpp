#pragma once
// The simulation state as VTK data objects: the fluid grid as vtkImageData with every
// output quantity as cell data, particles as vtkPolyData vertices with point data. The
// Catalyst adaptor hands these to the pipelines; tests read them back.
#include <vtkImageData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <map>
#include <string>
#include <vector>

#include "solver/state.hpp"

namespace demvof::catalyst {

/// One cell array per output quantity (1 or 3 components), in VTK's cell order
/// (x fastest), which is the order of OutputQuantity::compute; alpha also as point data
/// (cell_to_point), so that pipelines contour it without a filter of their own.
vtkSmartPointer<vtkImageData> fluid_grid(const State& state);

/// Point values of a cell field (nx*ny*nz, x fastest): each point the mean of the cells
/// that share it, as ParaView's Cell Data to Point Data computes it on an image.
std::vector<double> cell_to_point(const Grid& g, const std::vector<double>& cells);

/// One vertex per particle, with each scalar and vector attribute as point data.
vtkSmartPointer<vtkPolyData> particle_points(const ParticleView& particles);

/// A triangle surface (the vessel, the impeller) as polygons.
vtkSmartPointer<vtkPolyData> surface_polydata(const SurfaceView& surface);

/// The run's history for charts: point n sits at (times[n], 0, 0) and carries each
/// series' value n as point data ("time" included), NaN where a series was not yet reported.
vtkSmartPointer<vtkPolyData> history_polydata(const std::vector<double>& times,
                                              const std::map<std::string, std::vector<double>>& series);

}  // namespace demvof::catalyst
