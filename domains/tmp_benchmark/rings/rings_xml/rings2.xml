<problem>
   <objects>
      <obj>
         <name>table</name>
         <geom>table.obj</geom>
         <pose>1.000 -0.000 0.000 0.750 0.000 1.000 0.000 0.000 0.000 0.000 1.000 0.000</pose>
         <moveable>false</moveable>
      </obj>
      <obj>
         <name>peg1</name>
         <geom>rod.obj</geom>
         <pose>1.000 -0.000 0.000 0.620 0.000 1.000 0.000 0.200 0.000 0.000 1.000 0.720</pose>
         <moveable>false</moveable>
         <sssp><xmin>0</xmin><xmax>0</xmax><ymin>0</ymin><ymax>0</ymax><zmin>0</zmin><zmax>0</zmax></sssp>
         <attachments><name>disc2</name></attachments>
      </obj>
      <obj>
         <name>peg2</name>
         <geom>rod.obj</geom>
         <pose>1.000 -0.000 0.000 0.620 0.000 1.000 0.000 0.000 0.000 0.000 1.000 0.720</pose>
         <moveable>false</moveable>
         <sssp><xmin>0</xmin><xmax>0</xmax><ymin>0</ymin><ymax>0</ymax><zmin>0</zmin><zmax>0</zmax></sssp>
      </obj>
      <obj>
         <name>peg3</name>
         <geom>rod.obj</geom>
         <pose>1.000 -0.000 0.000 0.620 0.000 1.000 0.000 -0.200 0.000 0.000 1.000 0.720</pose>
         <moveable>false</moveable>
         <sssp><xmin>0</xmin><xmax>0</xmax><ymin>0</ymin><ymax>0</ymax><zmin>0</zmin><zmax>0</zmax></sssp>
      </obj>
      <obj>
         <name>disc2</name>
         <geom>disc2.obj</geom>
         <pose>1.000 -0.000 0.000 0.620 0.000 1.000 0.000 0.200 0.000 0.000 1.000 0.720</pose>
         <moveable>true</moveable>
         <grasps><gc type="side"><template>1.000 0.000 0.000 0.000 0.000 1.000 0.000 0.000 0.000 0.000 1.000 0.120</template><axis>0.0 0.0 1.0</axis></gc></grasps>
         <sssp><xmin>0</xmin><xmax>0</xmax><ymin>0</ymin><ymax>0</ymax><zmin>0.065</zmin><zmax>0.065</zmax></sssp>
         <sop><template>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0</template><axis>0.0 0.0 1.0</axis><distance>0.0</distance></sop>
         <attachments><name>disc1</name></attachments>
      </obj>
      <obj>
         <name>disc1</name>
         <geom>disc1.obj</geom>
         <pose>1.000 -0.000 0.000 0.620 0.000 1.000 0.000 0.200 0.000 0.000 1.000 0.786</pose>
         <moveable>true</moveable>
         <grasps><gc type="side"><template>1.000 0.000 0.000 0.000 0.000 1.000 0.000 0.000 0.000 0.000 1.000 0.120</template><axis>0.0 0.0 1.0</axis></gc></grasps>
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
