<?xml version="1.0" encoding="UTF-8"?>
<!-- Run 04's best of the two-step Table 3, evolved on the flat engine
     (experiment evolve, docs/reproducing.md section 3). It is robust in both engines
     and clears about 90 s sooner than Algorithm 1 in 3D. But on 3D seed 1000018 a
     6-module Snakebot it builds winds through all three high walls, and six robots
     clear inside it: the hole that reproducing.md describes. Run this file as the
     controller on that seed (README, "Commands") to see robots_cleared_in_chain 6.
     Kept here as the test case for closing the hole. -->
<genome xmlns="urn:snakeswarm:gp:genome:1" trees="5">
  <tree name="state0">
    <mul>
      <div>
        <div>
          <mul>
            <mul>
              <sub>
                <var name="requests"/>
                <const type="int">23</const>
              </sub>
              <mul>
                <var name="lowestPH"/>
                <var name="largestModuleSize"/>
              </mul>
            </mul>
            <sub>
              <mul>
                <const type="int">55</const>
                <const type="int">14</const>
              </mul>
              <mul>
                <var name="largestModuleSize"/>
                <const type="int">95</const>
              </mul>
            </sub>
          </mul>
          <mul>
            <div>
              <add>
                <var name="moduleImpact"/>
                <var name="lowestPH"/>
              </add>
              <add>
                <var name="moduleImpact"/>
                <sub>
                  <const type="int">87</const>
                  <var name="lowestPH"/>
                </sub>
              </add>
            </div>
            <mul>
              <add>
                <var name="moduleImpact"/>
                <var name="largestModuleSize"/>
              </add>
              <mul>
                <const type="float">0.09708527910740572</const>
                <var name="moduleImpact"/>
              </mul>
            </mul>
          </mul>
        </div>
        <div>
          <add>
            <div>
              <add>
                <var name="requests"/>
                <var name="lowestPH"/>
              </add>
              <div>
                <var name="lowestPH"/>
                <const type="float">0.24393227002989648</const>
              </div>
            </div>
            <sub>
              <div>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </div>
              <mul>
                <var name="requests"/>
                <var name="lowestPH"/>
              </mul>
            </sub>
          </add>
          <div>
            <add>
              <mul>
                <var name="requests"/>
                <const type="float">0.3203202026499461</const>
              </mul>
              <mul>
                <const type="int">89</const>
                <var name="largestModuleSize"/>
              </mul>
            </add>
            <sub>
              <mul>
                <var name="largestModuleSize"/>
                <var name="lowestPH"/>
              </mul>
              <sub>
                <var name="lowestPH"/>
                <var name="requests"/>
              </sub>
            </sub>
          </div>
        </div>
      </div>
      <div>
        <add>
          <div>
            <sub>
              <sub>
                <const type="float">0.8001847825062387</const>
                <var name="requests"/>
              </sub>
              <sub>
                <const type="int">94</const>
                <var name="largestModuleSize"/>
              </sub>
            </sub>
            <div>
              <div>
                <var name="lowestPH"/>
                <const type="float">0.24393227002989648</const>
              </div>
              <div>
                <var name="requests"/>
                <var name="lowestPH"/>
              </div>
            </div>
          </div>
          <mul>
            <sub>
              <sub>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </sub>
              <div>
                <var name="moduleImpact"/>
                <add>
                  <var name="moduleImpact"/>
                  <const type="float">0.9391552315701364</const>
                </add>
              </div>
            </sub>
            <add>
              <mul>
                <var name="moduleImpact"/>
                <var name="lowestPH"/>
              </mul>
              <sub>
                <const type="int">87</const>
                <var name="lowestPH"/>
              </sub>
            </add>
          </mul>
        </add>
        <add>
          <div>
            <add>
              <sub>
                <var name="moduleImpact"/>
                <const type="float">0.47157498460500613</const>
              </sub>
              <div>
                <var name="largestModuleSize"/>
                <var name="lowestPH"/>
              </div>
            </add>
            <sub>
              <div>
                <const type="int">19</const>
                <const type="int">18</const>
              </div>
              <div>
                <var name="lowestPH"/>
                <var name="lowestPH"/>
              </div>
            </sub>
          </div>
          <div>
            <div>
              <mul>
                <var name="requests"/>
                <const type="float">0.9563199839321248</const>
              </mul>
              <add>
                <var name="moduleImpact"/>
                <const type="float">0.9391552315701364</const>
              </add>
            </div>
            <add>
              <add>
                <const type="float">0.3508120954883607</const>
                <var name="requests"/>
              </add>
              <div>
                <var name="requests"/>
                <var name="requests"/>
              </div>
            </add>
          </div>
        </add>
      </div>
    </mul>
  </tree>
  <tree name="state1">
    <add>
      <div>
        <mul>
          <div>
            <div>
              <add>
                <var name="largestModuleSize"/>
                <var name="largestModuleSize"/>
              </add>
              <sub>
                <const type="float">0.6464933751045747</const>
                <const type="int">16</const>
              </sub>
            </div>
            <div>
              <add>
                <const type="float">0.8258743670471149</const>
                <const type="float">0.8673112405884553</const>
              </add>
              <mul>
                <var name="moduleImpact"/>
                <const type="int">83</const>
              </mul>
            </div>
          </div>
          <mul>
            <mul>
              <div>
                <var name="largestModuleSize"/>
                <var name="requests"/>
              </div>
              <sub>
                <var name="largestModuleSize"/>
                <const type="float">0.6600563456353035</const>
              </sub>
            </mul>
            <sub>
              <sub>
                <var name="moduleImpact"/>
                <const type="float">0.5859798846910962</const>
              </sub>
              <mul>
                <const type="int">24</const>
                <var name="requests"/>
              </mul>
            </sub>
          </mul>
        </mul>
        <div>
          <mul>
            <div>
              <div>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </div>
              <sub>
                <var name="moduleImpact"/>
                <var name="requests"/>
              </sub>
            </div>
            <sub>
              <sub>
                <var name="lowestPH"/>
                <const type="float">0.7581962873270376</const>
              </sub>
              <mul>
                <var name="largestModuleSize"/>
                <const type="float">0.5935940701513505</const>
              </mul>
            </sub>
          </mul>
          <sub>
            <sub>
              <div>
                <var name="requests"/>
                <var name="requests"/>
              </div>
              <add>
                <var name="lowestPH"/>
                <var name="requests"/>
              </add>
            </sub>
            <mul>
              <div>
                <const type="int">29</const>
                <var name="largestModuleSize"/>
              </div>
              <sub>
                <const type="float">0.784618902099971</const>
                <const type="float">0.6407077012171083</const>
              </sub>
            </mul>
          </sub>
        </div>
      </div>
      <sub>
        <var name="moduleImpact"/>
        <var name="requests"/>
      </sub>
    </add>
  </tree>
  <tree name="state2">
    <div>
      <add>
        <sub>
          <add>
            <div>
              <mul>
                <const type="int">31</const>
                <var name="moduleImpact"/>
              </mul>
              <div>
                <var name="largestModuleSize"/>
                <var name="lowestPH"/>
              </div>
            </div>
            <mul>
              <div>
                <var name="moduleImpact"/>
                <const type="int">25</const>
              </div>
              <add>
                <var name="moduleImpact"/>
                <var name="largestModuleSize"/>
              </add>
            </mul>
          </add>
          <add>
            <div>
              <div>
                <var name="requests"/>
                <var name="requests"/>
              </div>
              <sub>
                <const type="int">98</const>
                <const type="int">16</const>
              </sub>
            </div>
            <mul>
              <div>
                <const type="int">22</const>
                <var name="largestModuleSize"/>
              </div>
              <mul>
                <var name="lowestPH"/>
                <const type="float">0.8895995945911359</const>
              </mul>
            </mul>
          </add>
        </sub>
        <div>
          <div>
            <sub>
              <sub>
                <const type="float">0.04132869843119713</const>
                <var name="moduleImpact"/>
              </sub>
              <sub>
                <var name="moduleImpact"/>
                <var name="requests"/>
              </sub>
            </sub>
            <add>
              <add>
                <var name="lowestPH"/>
                <var name="largestModuleSize"/>
              </add>
              <sub>
                <const type="int">96</const>
                <var name="largestModuleSize"/>
              </sub>
            </add>
          </div>
          <div>
            <div>
              <add>
                <const type="float">0.10261366164803243</const>
                <var name="largestModuleSize"/>
              </add>
              <add>
                <const type="float">0.8839098249908788</const>
                <const type="int">90</const>
              </add>
            </div>
            <mul>
              <mul>
                <const type="float">0.8061760173728705</const>
                <const type="float">0.12000920599011144</const>
              </mul>
              <add>
                <div>
                  <add>
                    <sub>
                      <add>
                        <div>
                          <mul>
                            <const type="int">31</const>
                            <var name="moduleImpact"/>
                          </mul>
                          <div>
                            <var name="largestModuleSize"/>
                            <var name="lowestPH"/>
                          </div>
                        </div>
                        <mul>
                          <div>
                            <var name="moduleImpact"/>
                            <const type="int">25</const>
                          </div>
                          <add>
                            <var name="moduleImpact"/>
                            <var name="largestModuleSize"/>
                          </add>
                        </mul>
                      </add>
                      <add>
                        <div>
                          <div>
                            <var name="requests"/>
                            <var name="requests"/>
                          </div>
                          <sub>
                            <const type="int">98</const>
                            <const type="int">16</const>
                          </sub>
                        </div>
                        <mul>
                          <div>
                            <const type="int">22</const>
                            <var name="largestModuleSize"/>
                          </div>
                          <mul>
                            <var name="lowestPH"/>
                            <const type="float">0.8895995945911359</const>
                          </mul>
                        </mul>
                      </add>
                    </sub>
                    <div>
                      <div>
                        <sub>
                          <sub>
                            <const type="float">0.04132869843119713</const>
                            <var name="moduleImpact"/>
                          </sub>
                          <sub>
                            <var name="moduleImpact"/>
                            <var name="requests"/>
                          </sub>
                        </sub>
                        <add>
                          <add>
                            <var name="lowestPH"/>
                            <var name="largestModuleSize"/>
                          </add>
                          <sub>
                            <const type="int">96</const>
                            <var name="largestModuleSize"/>
                          </sub>
                        </add>
                      </div>
                      <div>
                        <div>
                          <add>
                            <const type="float">0.10261366164803243</const>
                            <var name="largestModuleSize"/>
                          </add>
                          <add>
                            <const type="float">0.8839098249908788</const>
                            <const type="int">90</const>
                          </add>
                        </div>
                        <mul>
                          <mul>
                            <const type="float">0.8061760173728705</const>
                            <const type="float">0.12000920599011144</const>
                          </mul>
                          <add>
                            <const type="float">0.6975007358190959</const>
                            <var name="lowestPH"/>
                          </add>
                        </mul>
                      </div>
                    </div>
                  </add>
                  <add>
                    <sub>
                      <mul>
                        <add>
                          <sub>
                            <var name="requests"/>
                            <var name="lowestPH"/>
                          </sub>
                          <div>
                            <var name="lowestPH"/>
                            <var name="lowestPH"/>
                          </div>
                        </add>
                        <mul>
                          <add>
                            <var name="moduleImpact"/>
                            <var name="moduleImpact"/>
                          </add>
                          <mul>
                            <var name="moduleImpact"/>
                            <var name="largestModuleSize"/>
                          </mul>
                        </mul>
                      </mul>
                      <add>
                        <mul>
                          <mul>
                            <const type="float">0.41779162448441864</const>
                            <var name="lowestPH"/>
                          </mul>
                          <mul>
                            <const type="int">50</const>
                            <var name="largestModuleSize"/>
                          </mul>
                        </mul>
                        <add>
                          <sub>
                            <var name="largestModuleSize"/>
                            <const type="float">0.44477299162728157</const>
                          </sub>
                          <div>
                            <var name="moduleImpact"/>
                            <var name="moduleImpact"/>
                          </div>
                        </add>
                      </add>
                    </sub>
                    <add>
                      <div>
                        <sub>
                          <add>
                            <const type="float">0.9873399164050647</const>
                            <var name="largestModuleSize"/>
                          </add>
                          <sub>
                            <const type="int">85</const>
                            <const type="float">0.5804034699808367</const>
                          </sub>
                        </sub>
                        <div>
                          <div>
                            <var name="largestModuleSize"/>
                            <var name="moduleImpact"/>
                          </div>
                          <add>
                            <var name="requests"/>
                            <const type="float">0.8305101463146709</const>
                          </add>
                        </div>
                      </div>
                      <add>
                        <div>
                          <div>
                            <var name="lowestPH"/>
                            <var name="moduleImpact"/>
                          </div>
                          <add>
                            <var name="lowestPH"/>
                            <var name="lowestPH"/>
                          </add>
                        </div>
                        <div>
                          <add>
                            <var name="lowestPH"/>
                            <const type="float">0.7684628022101903</const>
                          </add>
                          <mul>
                            <const type="float">0.03489573342704877</const>
                            <var name="lowestPH"/>
                          </mul>
                        </div>
                      </add>
                    </add>
                  </add>
                </div>
                <var name="lowestPH"/>
              </add>
            </mul>
          </div>
        </div>
      </add>
      <add>
        <sub>
          <mul>
            <add>
              <sub>
                <var name="requests"/>
                <var name="lowestPH"/>
              </sub>
              <div>
                <var name="lowestPH"/>
                <var name="lowestPH"/>
              </div>
            </add>
            <mul>
              <var name="moduleImpact"/>
              <mul>
                <var name="moduleImpact"/>
                <var name="largestModuleSize"/>
              </mul>
            </mul>
          </mul>
          <add>
            <mul>
              <add>
                <var name="moduleImpact"/>
                <var name="moduleImpact"/>
              </add>
              <mul>
                <var name="moduleImpact"/>
                <var name="largestModuleSize"/>
              </mul>
            </mul>
            <add>
              <sub>
                <var name="largestModuleSize"/>
                <const type="float">0.44477299162728157</const>
              </sub>
              <div>
                <var name="moduleImpact"/>
                <var name="moduleImpact"/>
              </div>
            </add>
          </add>
        </sub>
        <add>
          <div>
            <sub>
              <div>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </div>
              <sub>
                <const type="int">85</const>
                <const type="float">0.5804034699808367</const>
              </sub>
            </sub>
            <div>
              <div>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </div>
              <add>
                <var name="requests"/>
                <const type="float">0.8305101463146709</const>
              </add>
            </div>
          </div>
          <add>
            <div>
              <div>
                <add>
                  <add>
                    <var name="lowestPH"/>
                    <var name="largestModuleSize"/>
                  </add>
                  <sub>
                    <const type="int">96</const>
                    <var name="largestModuleSize"/>
                  </sub>
                </add>
                <var name="moduleImpact"/>
              </div>
              <add>
                <var name="lowestPH"/>
                <var name="lowestPH"/>
              </add>
            </div>
            <div>
              <add>
                <var name="lowestPH"/>
                <const type="float">0.7684628022101903</const>
              </add>
              <mul>
                <const type="float">0.03489573342704877</const>
                <var name="lowestPH"/>
              </mul>
            </div>
          </add>
        </add>
      </add>
    </div>
  </tree>
  <tree name="state3">
    <mul>
      <add>
        <div>
          <add>
            <div>
              <add>
                <var name="largestModuleSize"/>
                <const type="int">78</const>
              </add>
              <add>
                <var name="requests"/>
                <var name="largestModuleSize"/>
              </add>
            </div>
            <sub>
              <add>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </add>
              <div>
                <var name="largestModuleSize"/>
                <const type="float">0.01295649396323384</const>
              </div>
            </sub>
          </add>
          <div>
            <div>
              <sub>
                <const type="float">0.12712992051351168</const>
                <const type="int">95</const>
              </sub>
              <div>
                <const type="float">0.03178377000271193</const>
                <const type="int">24</const>
              </div>
            </div>
            <mul>
              <mul>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </mul>
              <add>
                <var name="lowestPH"/>
                <var name="lowestPH"/>
              </add>
            </mul>
          </div>
        </div>
        <mul>
          <add>
            <mul>
              <add>
                <var name="moduleImpact"/>
                <var name="moduleImpact"/>
              </add>
              <add>
                <const type="int">60</const>
                <var name="lowestPH"/>
              </add>
            </mul>
            <add>
              <sub>
                <var name="lowestPH"/>
                <var name="requests"/>
              </sub>
              <div>
                <var name="moduleImpact"/>
                <var name="lowestPH"/>
              </div>
            </add>
          </add>
          <add>
            <div>
              <mul>
                <var name="moduleImpact"/>
                <var name="requests"/>
              </mul>
              <add>
                <var name="requests"/>
                <var name="largestModuleSize"/>
              </add>
            </div>
            <sub>
              <mul>
                <var name="moduleImpact"/>
                <var name="largestModuleSize"/>
              </mul>
              <mul>
                <const type="int">88</const>
                <const type="int">67</const>
              </mul>
            </sub>
          </add>
        </mul>
      </add>
      <mul>
        <mul>
          <mul>
            <div>
              <add>
                <const type="float">0.25270485918519947</const>
                <const type="int">32</const>
              </add>
              <div>
                <var name="moduleImpact"/>
                <var name="largestModuleSize"/>
              </div>
            </div>
            <add>
              <mul>
                <const type="float">0.0883792284130469</const>
                <var name="largestModuleSize"/>
              </mul>
              <sub>
                <const type="float">0.5996312965116952</const>
                <var name="moduleImpact"/>
              </sub>
            </add>
          </mul>
          <mul>
            <mul>
              <mul>
                <var name="largestModuleSize"/>
                <const type="int">18</const>
              </mul>
              <add>
                <var name="largestModuleSize"/>
                <var name="lowestPH"/>
              </add>
            </mul>
            <mul>
              <sub>
                <const type="int">56</const>
                <var name="lowestPH"/>
              </sub>
              <add>
                <var name="lowestPH"/>
                <var name="moduleImpact"/>
              </add>
            </mul>
          </mul>
        </mul>
        <mul>
          <sub>
            <sub>
              <mul>
                <var name="lowestPH"/>
                <var name="moduleImpact"/>
              </mul>
              <add>
                <var name="lowestPH"/>
                <const type="int">64</const>
              </add>
            </sub>
            <add>
              <sub>
                <const type="float">0.6918253752644763</const>
                <const type="float">0.9645121395253704</const>
              </sub>
              <mul>
                <const type="int">88</const>
                <const type="int">67</const>
              </mul>
            </add>
          </sub>
          <add>
            <var name="largestModuleSize"/>
            <const type="int">78</const>
          </add>
        </mul>
      </mul>
    </mul>
  </tree>
  <tree name="state4">
    <sub>
      <mul>
        <mul>
          <sub>
            <mul>
              <sub>
                <var name="moduleImpact"/>
                <const type="float">0.3135449856474999</const>
              </sub>
              <mul>
                <var name="lowestPH"/>
                <var name="largestModuleSize"/>
              </mul>
            </mul>
            <mul>
              <div>
                <const type="float">0.3550450034357706</const>
                <var name="lowestPH"/>
              </div>
              <mul>
                <var name="lowestPH"/>
                <var name="requests"/>
              </mul>
            </mul>
          </sub>
          <mul>
            <sub>
              <add>
                <var name="requests"/>
                <var name="requests"/>
              </add>
              <sub>
                <const type="int">47</const>
                <var name="moduleImpact"/>
              </sub>
            </sub>
            <mul>
              <add>
                <const type="int">87</const>
                <const type="float">0.7483372699529593</const>
              </add>
              <mul>
                <var name="lowestPH"/>
                <const type="int">3</const>
              </mul>
            </mul>
          </mul>
        </mul>
        <sub>
          <sub>
            <div>
              <div>
                <var name="largestModuleSize"/>
                <var name="largestModuleSize"/>
              </div>
              <add>
                <const type="float">0.6573180969380994</const>
                <var name="largestModuleSize"/>
              </add>
            </div>
            <mul>
              <add>
                <var name="moduleImpact"/>
                <const type="int">49</const>
              </add>
              <sub>
                <const type="int">16</const>
                <const type="float">0.15209192511460223</const>
              </sub>
            </mul>
          </sub>
          <add>
            <div>
              <mul>
                <var name="requests"/>
                <const type="int">82</const>
              </mul>
              <add>
                <var name="moduleImpact"/>
                <const type="int">90</const>
              </add>
            </div>
            <mul>
              <sub>
                <var name="requests"/>
                <var name="largestModuleSize"/>
              </sub>
              <sub>
                <const type="int">3</const>
                <var name="largestModuleSize"/>
              </sub>
            </mul>
          </add>
        </sub>
      </mul>
      <sub>
        <sub>
          <mul>
            <sub>
              <add>
                <var name="largestModuleSize"/>
                <const type="int">52</const>
              </add>
              <add>
                <var name="moduleImpact"/>
                <const type="float">0.20245967308682156</const>
              </add>
            </sub>
            <div>
              <div>
                <var name="largestModuleSize"/>
                <const type="int">12</const>
              </div>
              <sub>
                <add>
                  <var name="requests"/>
                  <var name="requests"/>
                </add>
                <sub>
                  <const type="int">47</const>
                  <var name="moduleImpact"/>
                </sub>
              </sub>
            </div>
          </mul>
          <add>
            <add>
              <add>
                <const type="float">0.7771768435412527</const>
                <var name="largestModuleSize"/>
              </add>
              <sub>
                <mul>
                  <sub>
                    <var name="moduleImpact"/>
                    <const type="float">0.3135449856474999</const>
                  </sub>
                  <mul>
                    <var name="lowestPH"/>
                    <var name="largestModuleSize"/>
                  </mul>
                </mul>
                <var name="moduleImpact"/>
              </sub>
            </add>
            <add>
              <div>
                <const type="int">48</const>
                <var name="requests"/>
              </div>
              <add>
                <div>
                  <mul>
                    <var name="requests"/>
                    <const type="int">82</const>
                  </mul>
                  <add>
                    <var name="moduleImpact"/>
                    <const type="int">90</const>
                  </add>
                </div>
                <mul>
                  <sub>
                    <var name="requests"/>
                    <var name="largestModuleSize"/>
                  </sub>
                  <sub>
                    <const type="int">3</const>
                    <var name="largestModuleSize"/>
                  </sub>
                </mul>
              </add>
            </add>
          </add>
        </sub>
        <mul>
          <sub>
            <add>
              <sub>
                <const type="int">34</const>
                <var name="largestModuleSize"/>
              </sub>
              <div>
                <var name="lowestPH"/>
                <var name="moduleImpact"/>
              </div>
            </add>
            <mul>
              <add>
                <var name="requests"/>
                <var name="moduleImpact"/>
              </add>
              <mul>
                <const type="int">41</const>
                <var name="largestModuleSize"/>
              </mul>
            </mul>
          </sub>
          <sub>
            <sub>
              <sub>
                <var name="largestModuleSize"/>
                <var name="moduleImpact"/>
              </sub>
              <mul>
                <var name="moduleImpact"/>
                <const type="float">0.6328132173529191</const>
              </mul>
            </sub>
            <mul>
              <mul>
                <var name="moduleImpact"/>
                <const type="float">0.6382423342807697</const>
              </mul>
              <add>
                <var name="requests"/>
                <const type="float">0.3828972485987896</const>
              </add>
            </mul>
          </sub>
        </mul>
      </sub>
    </sub>
  </tree>
</genome>
