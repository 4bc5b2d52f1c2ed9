<problem>
   <objects>
      <obj>
         <name>table</name>
         <geom>table.obj</geom>
         <pose>1.000 -0.000 0.000 0.750 0.000 1.000 0.000 0.000 0.000 0.000 1.000 0.000</pose>
         <moveable>false</moveable>
         <sssp><xmin>-0.2</xmin><xmax>0.0</xmax><ymin>-0.3</ymin><ymax>0.0</ymax><zmin>0.72</zmin><zmax>0.72</zmax></sssp>
      </obj>
      <obj>
         <name>green_tray</name>
         <geom>tray.obj</geom>
         <pose>1.000 -0.000 0.000 0.650 0.000 1.000 0.000 0.250 0.000 0.000 1.000 0.720</pose>
         <moveable>false</moveable>
         <sssp><xmin>-0.06</xmin><xmax>0.06</xmax><ymin>-0.06</ymin><ymax>0.06</ymax><zmin>0.005</zmin><zmax>0.005</zmax></sssp>
      </obj>
      <obj>
         <name>block_a</name>
         <geom>cube.obj</geom>
         <pose>1.000 -0.000 0.000 0.650 0.000 1.000 0.000 -0.150 0.000 0.000 1.000 0.722</pose>
         <moveable>true</moveable>
         <grasps><gc type="top"><template>0.000 0.000 -1.000 0.000 0.000 -1.000 0.000 0.000 -1.000 0.000 0.000 0.030</template><axis>0.0 0.0 1.0</axis></gc></grasps>
         <sssp><xmin>0.0</xmin><xmax>0.0</xmax><ymin>0.0</ymin><ymax>0.0</ymax><zmin>0.05</zmin><zmax>0.05</zmax></sssp>
         <sop><template>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0</template><axis>0.0 0.0 1.0</axis><distance>0.0</distance></sop>
      </obj>
      <obj>
         <name>block_b</name>
         <geom>cube.obj</geom>
         <pose>1.000 -0.000 0.000 0.650 0.000 1.000 0.000 0.250 0.000 0.000 1.000 0.726</pose>
         <moveable>true</moveable>
         <grasps><gc type="top"><template>0.000 0.000 -1.000 0.000 0.000 -1.000 0.000 0.000 -1.000 0.000 0.000 0.030</template><axis>0.0 0.0 1.0</axis></gc></grasps>
         <sssp><xmin>0.0</xmin><xmax>0.0</xmax><ymin>0.0</ymin><ymax>0.0</ymax><zmin>0.05</zmin><zmax>0.05</zmax></sssp>
         <sop><template>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0</template><axis>0.0 0.0 1.0</axis><distance>0.0</distance></sop>
      </obj>
   </objects>
   <robots>
      <robot>
         <name>fetch</name>
         <basepose>1.000 -0.000 0.000 0.000 0.000 1.000 0.000 0.000 0.000 0.000 1.000 0.000</basepose>
         <movebase>false</movebase>
      </robot>
   </robots>
</problem>
